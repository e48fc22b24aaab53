set terminal pngcairo size 900,600
set output 'docs/bench/adaptive-error.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Error against time: uniform jittered 1 to 64 spp and adaptive 4 to 256 spp'
set xlabel 'render time (s)'
set ylabel 'RMSE against 1024-spp jittered'
set logscale xy
set key outside right
plot 'docs/bench/adaptive.csv' every ::0::7 using 4:8 with linespoints title 'default uniform', \
     '' every ::8::23 using 4:8 with linespoints title 'default adaptive', \
     '' every ::24::31 using 4:8 with linespoints title 'cornell uniform', \
     '' every ::32::47 using 4:8 with linespoints title 'cornell adaptive', \
     '' every ::48::55 using 4:8 with linespoints title 'textured uniform', \
     '' every ::56::71 using 4:8 with linespoints title 'textured adaptive', \
     '' every ::72::79 using 4:8 with linespoints title 'kitchen uniform', \
     '' every ::80::95 using 4:8 with linespoints title 'kitchen adaptive'
