set terminal pngcairo size 900,600
set output 'docs/bench/texture-filter-error.png'
set datafile separator ','
set key autotitle columnhead
set grid
set title 'Error against time: bilinear and trilinear lookups at 1, 4 and 16 spp'
set xlabel 'render time (s)'
set ylabel 'RMSE against 1024-spp bilinear'
set logscale xy
set key outside right
plot 'docs/bench/texture-filter.csv' every ::0::2 using 4:7 with linespoints title 'receding plane bilinear', \
     '' every ::3::5 using 4:7 with linespoints title 'receding plane trilinear', \
     '' every ::6::8 using 4:7 with linespoints title 'textured bilinear', \
     '' every ::9::11 using 4:7 with linespoints title 'textured trilinear'
