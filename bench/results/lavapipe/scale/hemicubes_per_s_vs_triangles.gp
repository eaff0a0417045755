# hemicubes_per_s_vs_triangles.png from results.json of bench/experiments/scale.json (radiosity bench); redraw: gnuplot hemicubes_per_s_vs_triangles.gp
if (!exists("outfile")) outfile = "hemicubes_per_s_vs_triangles.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Scale: hemicubes per second against triangles"
set xlabel "triangles"
set ylabel "hemicubes per second"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
106780 140.174255 ""
314356 84.6933607 ""
930492 34.5310837 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
