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
16 3.55391201e-06 ""
32 4.05407867e-06 ""
64 4.4588706e-06 ""
128 6.06783023e-06 ""
256 1.24974879e-05 ""
512 3.38318309e-05 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
