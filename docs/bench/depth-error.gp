set terminal pngcairo size 900,600
set output 'docs/bench/depth-error.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Error against time by max depth (0 to 16; reference: 32)'
set xlabel 'render time (s)'
set ylabel 'RMSE against max depth 32'
set logscale xy
set key off
plot 'docs/bench/depth.csv' using 2:6 with linespoints, '' using 2:6:1 with labels offset 1,0.5 notitle
