set terminal pngcairo size 900,600
set output 'docs/bench/tile-size.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Tile size against render time (the report''s Table 2)'
set xlabel 'tile side (pixels)'
set logscale x 2
set ylabel 'render time (s)'
set key off
plot 'docs/bench/tile-size.csv' using 1:3:4:5 with yerrorlines
