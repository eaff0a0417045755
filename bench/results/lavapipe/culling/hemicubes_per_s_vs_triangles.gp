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
1400 533.655599 ""
5056 325.134115 ""
20172 156.035084 ""
71834 55.9967525 ""
EOD
$s1 << EOD
1400 375.571452 ""
5056 169.137908 ""
20172 56.0393825 ""
71834 17.4031534 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_culling=true", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_culling=false"
