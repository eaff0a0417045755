# error_vs_time.png from results.json of bench/experiments/error_vs_time_analytic.json (radiosity bench); redraw: gnuplot error_vs_time.gp
if (!exists("outfile")) outfile = "error_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Parallel squares: relative error of the receiver's mean B against solve time"
set xlabel "solve time (s)"
set ylabel "relative error"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
2.31637047 0.0136290154 "8"
2.25742889 0.00112914687 "16"
2.48071947 0.000185352973 "32"
2.48435941 0.000955629629 "64"
3.5789405 0.000910220625 "128"
6.82810948 0.000953270897 "256"
18.0762365 0.000961666652 "512"
EOD
$s1 << EOD
2.40609222 0.0136290154 "8"
2.3691565 0.00112914687 "16"
2.71106534 0.000185352973 "32"
2.31700056 0.000955629629 "64"
3.44396107 0.000910220625 "128"
6.17678885 0.000953270897 "256"
13.3457051 0.000961666652 "512"
EOD
$s2 << EOD
0.165666654 0.000380060611 "1"
0.217125466 0.000380060611 "4"
0.475020743 0.000380060611 "16"
2.08881854 0.000380060611 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
