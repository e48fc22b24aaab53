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
     '' every ::8::21 using 4:8 with linespoints title 'default adaptive', \
     '' every ::22::29 using 4:8 with linespoints title 'cornell uniform', \
     '' every ::30::43 using 4:8 with linespoints title 'cornell adaptive', \
     '' every ::44::51 using 4:8 with linespoints title 'textured uniform', \
     '' every ::52::65 using 4:8 with linespoints title 'textured adaptive', \
     '' every ::66::73 using 4:8 with linespoints title 'kitchen uniform', \
     '' every ::74::87 using 4:8 with linespoints title 'kitchen adaptive'
