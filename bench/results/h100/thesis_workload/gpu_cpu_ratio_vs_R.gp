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
16 0.796946105 ""
32 0.653769925 ""
64 0.683032233 ""
128 1.19308561 ""
256 3.16020623 ""
512 10.0825954 ""
EOD
$s1 << EOD
16 0.988149847 ""
32 0.699629456 ""
64 0.552047076 ""
128 0.52134898 ""
256 0.470793771 ""
512 0.34468988 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "accumulation=device", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "accumulation=cpu"
