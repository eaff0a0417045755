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
16 0.982350707 ""
32 1.15647888 ""
64 1.13028873 ""
128 1.28775765 ""
256 1.96453009 ""
512 4.28596014 ""
EOD
$s1 << EOD
16 0.926038789 ""
32 0.966290793 ""
64 1.03821481 ""
128 1.23385138 ""
256 1.61156298 ""
512 3.15102692 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
