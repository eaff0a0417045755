# gpu_cpu_ratio_vs_R.png from results.json of bench/experiments/thesis_workload.json (radiosity bench); redraw: gnuplot gpu_cpu_ratio_vs_R.gp
if (!exists("outfile")) outfile = "gpu_cpu_ratio_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: GPU/CPU workload ratio against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "device time / host time"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 1.83277345 ""
32 1.13315536 ""
64 0.980850086 ""
128 1.06569194 ""
256 1.84691033 ""
512 5.58201458 ""
EOD
$s1 << EOD
16 1.68934271 ""
32 1.30411241 ""
64 1.07061444 ""
128 0.725779695 ""
256 0.479653556 ""
512 0.353563087 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
