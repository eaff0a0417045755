# row_memory_vs_triangles.png from results.json of bench/experiments/scale.json (radiosity bench); redraw: gnuplot row_memory_vs_triangles.gp
if (!exists("outfile")) outfile = "row_memory_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Scale: peak row memory against triangles"
set xlabel "triangles"
set ylabel "rows held at most (bytes)"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
106780 268014500 ""
314356 929556816 ""
930492 3.22022351e+09 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
