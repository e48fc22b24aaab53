set terminal pngcairo size 900,600
set output 'docs/bench/spp-error.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Error against time by sampling strategy (spp 1 to 64)'
set xlabel 'render time (s)'
set ylabel 'RMSE against 1024-spp jittered'
set logscale xy
plot 'docs/bench/spp.csv' every ::0::5 using 3:6 with linespoints title 'jittered', \
     '' every ::6::11 using 3:6 with linespoints title 'regular', \
     '' every ::12::17 using 3:6 with linespoints title 'random'
