# evictions_vs_triangles.png from results.json of bench/experiments/scale.json (radiosity bench); redraw: gnuplot evictions_vs_triangles.gp
if (!exists("outfile")) outfile = "evictions_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Scale: rows evicted (and rendered again) against triangles"
set xlabel "triangles"
set ylabel "row evictions"
set grid
set key outside right top
set logscale x 10
$s0 << EOD
106780 0 ""
314356 0 ""
930492 0 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
