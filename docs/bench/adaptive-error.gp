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
plot 'docs/bench/adaptive.csv' every ::0::7 using 4:8 with linespoints title 'default uniform',      '' every ::8::19 using 4:8 with linespoints title 'default adaptive',      '' every ::20::27 using 4:8 with linespoints title 'cornell uniform',      '' every ::28::39 using 4:8 with linespoints title 'cornell adaptive',      '' every ::40::47 using 4:8 with linespoints title 'textured uniform',      '' every ::48::59 using 4:8 with linespoints title 'textured adaptive',      '' every ::60::67 using 4:8 with linespoints title 'kitchen uniform',      '' every ::68::79 using 4:8 with linespoints title 'kitchen adaptive'
