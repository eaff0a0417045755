# error_vs_R.png from results.json of bench/experiments/error_vs_time_perpendicular.json (radiosity bench); redraw: gnuplot error_vs_R.gp
if (!exists("outfile")) outfile = "error_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Perpendicular squares: relative error of the receiver's mean B against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "relative error"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (8, 16, 32, 64, 128, 256, 512)
set xrange [6.66666667:614.4]
$s0 << EOD
8 0.00420953724 ""
16 0.000365836397 ""
32 0.00088093442 ""
64 0.000398364497 ""
128 0.000366364055 ""
256 0.000365150321 ""
512 0.000368362181 ""
EOD
$s1 << EOD
8 0.00391484621 ""
16 0.000608328075 ""
32 0.00090640636 ""
64 0.000344741282 ""
128 0.000368490664 ""
256 0.0003569899 ""
512 0.000368366996 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid"
