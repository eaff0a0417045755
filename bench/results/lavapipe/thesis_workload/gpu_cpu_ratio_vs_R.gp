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
16 91.155524 ""
32 62.1986618 ""
64 62.9899068 ""
128 79.9806837 ""
256 124.760488 ""
512 277.088701 ""
EOD
$s1 << EOD
16 72.4491966 ""
32 53.573497 ""
64 44.990888 ""
128 26.872867 ""
256 11.6793731 ""
512 5.72797926 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
