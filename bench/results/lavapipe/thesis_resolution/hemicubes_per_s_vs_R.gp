# hemicubes_per_s_vs_R.png from results.json of bench/experiments/thesis_resolution.json (radiosity bench); redraw: gnuplot hemicubes_per_s_vs_R.gp
if (!exists("outfile")) outfile = "hemicubes_per_s_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: hemicubes per second against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "hemicubes per second"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 460.033744 ""
32 438.732958 ""
64 373.085911 ""
128 333.555568 ""
256 201.202059 ""
512 84.8851846 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
