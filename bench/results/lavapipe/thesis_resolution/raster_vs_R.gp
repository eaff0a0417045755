# raster_vs_R.png from results.json of bench/experiments/thesis_resolution.json (radiosity bench); redraw: gnuplot raster_vs_R.gp
if (!exists("outfile")) outfile = "raster_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: device rasterization time (timestamps) against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "raster time on the device (s)"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 0.349426012 ""
32 0.354953513 ""
64 0.407702884 ""
128 0.422002447 ""
256 0.589656384 ""
512 1.08111098 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
