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
0.50661045 0.0136290154 "8"
0.502830286 0.00112914687 "16"
0.58737931 0.000185352973 "32"
0.64274549 0.000955629629 "64"
0.744751654 0.000910220625 "128"
1.36936482 0.000953270897 "256"
4.21851228 0.000961666652 "512"
EOD
$s1 << EOD
0.42703015 0.0136290154 "8"
0.448799846 0.00112914687 "16"
0.493918777 0.000185352973 "32"
0.572723174 0.000955629629 "64"
0.672381063 0.000910220625 "128"
1.31329596 0.000953270897 "256"
4.17883886 0.000961666652 "512"
EOD
$s2 << EOD
0.081821555 0.000380060611 "1"
0.111425947 0.000380060611 "4"
0.177934627 0.000380060611 "16"
0.576607001 0.000380060611 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
