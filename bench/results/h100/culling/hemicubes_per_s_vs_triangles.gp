# hemicubes_per_s_vs_triangles.png from results.json of bench/experiments/culling.json (radiosity bench); redraw: gnuplot hemicubes_per_s_vs_triangles.gp
if (!exists("outfile")) outfile = "hemicubes_per_s_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: hemicubes per second against triangles, with and without culling (R = 128)"
set xlabel "triangles"
set ylabel "hemicubes per second"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
1400 14294.3364 ""
5056 7874.90546 ""
20172 3196.52172 ""
71834 901.292691 ""
EOD
$s1 << EOD
1400 14537.7659 ""
5056 6436.38389 ""
20172 2253.11563 ""
71834 636.3361 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_culling=true", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_culling=false"
