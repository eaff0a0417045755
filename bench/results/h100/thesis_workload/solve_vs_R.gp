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
16 0.011857195 ""
32 0.016273093 ""
64 0.017600544 ""
128 0.02255498 ""
256 0.046088495 ""
512 0.1062404 ""
EOD
$s1 << EOD
16 0.012797522 ""
32 0.015668359 ""
64 0.018075525 ""
128 0.03441511 ""
256 0.098271381 ""
512 0.357158152 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
