set terminal pngcairo size 900,600
set output 'docs/bench/leaf-size.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Leaf size against build and render time (the report''s Figure 3)'
set xlabel 'most triangles per leaf'
set logscale x 2
set ylabel 'render time (s)'
set y2label 'build time (ms)'
set ytics nomirror
set y2tics
set key top center
plot 'docs/bench/leaf-size.csv' every ::0::7 using 1:5:6:7 with yerrorlines title 'render (s)', \
     '' every ::0::7 using 1:2:3:4 axes x1y2 with yerrorlines title 'build (ms)'
