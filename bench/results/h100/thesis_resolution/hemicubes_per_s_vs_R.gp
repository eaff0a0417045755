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
16 15206.3542 ""
32 11615.2421 ""
64 9597.569 ""
128 7454.81848 ""
256 4078.1354 ""
512 1669.50291 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 notitle
