# drawn_fraction_vs_triangles.png from results.json of bench/experiments/culling.json (radiosity bench); redraw: gnuplot drawn_fraction_vs_triangles.gp
if (!exists("outfile")) outfile = "drawn_fraction_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: fraction of the triangles each face draws (R = 128)"
set xlabel "triangles"
set ylabel "triangles drawn / triangles x faces"
set grid
set key outside right top
set logscale x 10
$s0 << EOD
1400 0.413390756 ""
5056 0.310975808 ""
20172 0.216213491 ""
71834 0.197696107 ""
EOD
$s1 << EOD
1400 1 ""
5056 1 ""
20172 1 ""
71834 1 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_culling=true", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_culling=false"
