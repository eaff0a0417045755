# raster_vs_triangles.png from results.json of bench/experiments/culling.json (radiosity bench); redraw: gnuplot raster_vs_triangles.gp
if (!exists("outfile")) outfile = "raster_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: device rasterization time against triangles, with and without culling (R = 128)"
set xlabel "triangles"
set ylabel "rasterization, timestamps (s)"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
1400 0.006116672 ""
5056 0.008652544 ""
20172 0.012279104 ""
71834 0.025509056 ""
EOD
$s1 << EOD
1400 0.006260352 ""
5056 0.013474592 ""
20172 0.035789408 ""
71834 0.109887392 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_culling=true", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_culling=false"
