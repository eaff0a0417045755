# solve_vs_R.png from results.json of bench/experiments/thesis_workload.json (radiosity bench); redraw: gnuplot solve_vs_R.gp
if (!exists("outfile")) outfile = "solve_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: solve time against hemicube size, per accumulation path"
set xlabel "hemicube resolution R"
set ylabel "solve time (s)"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 0.010128846 ""
32 0.011796905 ""
64 0.012841064 ""
128 0.01782529 ""
256 0.036405495 ""
512 0.097816661 ""
EOD
$s1 << EOD
16 0.011303421 ""
32 0.01410195 ""
64 0.018115806 ""
128 0.033857033 ""
256 0.097408165 ""
512 0.35689551 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
