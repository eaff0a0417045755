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
16 0.018936703 ""
32 0.023040292 ""
64 0.025463183 ""
128 0.028095986 ""
256 0.044316923 ""
512 0.106909069 ""
EOD
$s1 << EOD
16 0.021346377 ""
32 0.023826692 ""
64 0.026750913 ""
128 0.039171794 ""
256 0.100006107 ""
512 0.356957528 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
