set terminal pngcairo size 900,600
set output 'docs/bench/threads.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Speed-up against threads'
set xlabel 'threads'
set ylabel 'speed-up'
set key left
plot 'docs/bench/threads.csv' using 1:5 with linespoints title 'measured', x title 'linear'
