# time_per_vertex_vs_vertices.png from results.json of bench/experiments/thesis_complexity.json (radiosity bench); redraw: gnuplot time_per_vertex_vs_vertices.gp
if (!exists("outfile")) outfile = "time_per_vertex_vs_vertices.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: solve time per vertex against model complexity (R = 128)"
set xlabel "display vertices"
set ylabel "solve time per vertex (s)"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
288 0.000769693191 "120"
910 0.000340854166 "60"
2898 0.000197843148 "30"
10807 0.000101808868 "15"
37269 8.08866211e-05 "7.5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle, \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle
