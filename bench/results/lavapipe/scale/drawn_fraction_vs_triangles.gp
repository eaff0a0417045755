# drawn_fraction_vs_triangles.png from results.json of bench/experiments/scale.json (radiosity bench); redraw: gnuplot drawn_fraction_vs_triangles.gp
if (!exists("outfile")) outfile = "drawn_fraction_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Scale: fraction of the triangles a face draws"
set xlabel "triangles"
set ylabel "triangles drawn / triangles x faces"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
106780 0.310646255 ""
314356 0.204948799 ""
930492 0.162137093 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
