# error_vs_R.png from results.json of bench/experiments/error_vs_time_analytic.json (radiosity bench); redraw: gnuplot error_vs_R.gp
if (!exists("outfile")) outfile = "error_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Parallel squares: relative error of the receiver's mean B against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "relative error"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (8, 16, 32, 64, 128, 256, 512)
set xrange [6.66666667:614.4]
$s0 << EOD
8 0.0136290154 ""
16 0.00112914687 ""
32 0.000185352973 ""
64 0.000955629628 ""
128 0.000910220625 ""
256 0.00095318248 ""
512 0.000961728827 ""
EOD
$s1 << EOD
8 0.0136290154 ""
16 0.00112914687 ""
32 0.000185352973 ""
64 0.000955629628 ""
128 0.000910220625 ""
256 0.00095318248 ""
512 0.000961728827 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid"
