# time_per_vertex_vs_R.png from results.json of bench/experiments/thesis_resolution.json (radiosity bench); redraw: gnuplot time_per_vertex_vs_R.gp
if (!exists("outfile")) outfile = "time_per_vertex_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: solve time per vertex against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "solve time per vertex (s)"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 0.000131265313 ""
32 0.000137638334 ""
64 0.000161856751 ""
128 0.000181038721 ""
256 0.000300128507 ""
512 0.000711390023 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
