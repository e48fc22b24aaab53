set terminal pngcairo size 900,600
set output 'docs/bench/light-samples-error.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Error against time by light samples per shading point (1 to 256)'
set xlabel 'render time (s)'
set ylabel 'RMSE against 1024 light samples'
set logscale xy
set key off
plot 'docs/bench/light-samples.csv' using 2:6 with linespoints, '' using 2:6:1 with labels offset 1,0.5 notitle
