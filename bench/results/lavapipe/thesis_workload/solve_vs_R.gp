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
16 0.388944659 ""
32 0.391435825 ""
64 0.420750509 ""
128 0.523284387 ""
256 0.851142624 ""
512 2.12782278 ""
EOD
$s1 << EOD
16 0.376051765 ""
32 0.387860831 ""
64 0.444643299 ""
128 0.560134215 ""
256 0.703940315 ""
512 1.67671795 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
