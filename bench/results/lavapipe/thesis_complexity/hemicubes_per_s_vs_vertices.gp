# hemicubes_per_s_vs_vertices.png from results.json of bench/experiments/thesis_complexity.json (radiosity bench); redraw: gnuplot hemicubes_per_s_vs_vertices.gp
if (!exists("outfile")) outfile = "hemicubes_per_s_vs_vertices.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: hemicubes per second against model complexity (R = 128)"
set xlabel "display vertices"
set ylabel "hemicubes per second"
set grid
set key outside right top
set logscale x 10
$s0 << EOD
288 789.455975 "120"
910 564.193463 "60"
2898 305.223982 "30"
10807 159.054986 "15"
37269 58.0515226 "7.5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle, \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle
