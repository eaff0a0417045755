# solve_vs_triangles.png from results.json of bench/experiments/scale.json (radiosity bench); redraw: gnuplot solve_vs_triangles.gp
if (!exists("outfile")) outfile = "solve_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Scale: solve time against triangles"
set xlabel "triangles"
set ylabel "solve (s)"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
106780 10.3014637 ""
314356 51.1492278 ""
930492 371.607219 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
