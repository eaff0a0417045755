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
16 262.346134 ""
32 203.818125 ""
64 175.608046 ""
128 194.018859 ""
256 293.998759 ""
512 558.7929 ""
EOD
$s1 << EOD
16 219.86021 ""
32 156.678703 ""
64 120.486733 ""
128 71.8920722 ""
256 27.7739164 ""
512 10.8799757 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
