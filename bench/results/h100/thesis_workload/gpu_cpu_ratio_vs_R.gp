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
16 0.646216126 ""
32 0.409182654 ""
64 0.419458685 ""
128 0.761125939 ""
256 1.51764841 ""
512 5.23246481 ""
EOD
$s1 << EOD
16 0.841332509 ""
32 0.63078051 ""
64 0.571303496 ""
128 0.519787367 ""
256 0.46805245 ""
512 0.345895813 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
