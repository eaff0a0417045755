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
1400 0.225859798 ""
5056 0.440124159 ""
20172 0.929884184 ""
71834 2.83907544 ""
EOD
$s1 << EOD
1400 0.378369514 ""
5056 0.950022674 ""
20172 2.97028444 ""
71834 9.73070782 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_culling=true", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_culling=false"
