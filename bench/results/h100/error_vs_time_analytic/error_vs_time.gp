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
0.013684445 0.0136290154 "8"
0.015974805 0.00112914687 "16"
0.017898098 0.000185352973 "32"
0.018624808 0.000955629628 "64"
0.031635321 0.000910220625 "128"
0.064530947 0.00095318248 "256"
0.196779171 0.000961728827 "512"
EOD
$s1 << EOD
0.020604168 0.0136290154 "8"
0.018268053 0.00112914687 "16"
0.020271024 0.000185352973 "32"
0.022776622 0.000955629628 "64"
0.034339826 0.000910220625 "128"
0.067779926 0.00095318248 "256"
0.198190264 0.000961728827 "512"
EOD
$s2 << EOD
0.132101959 0.000380060611 "1"
0.136294764 0.000380060611 "4"
0.196748219 0.000380060611 "16"
0.537525107 0.000380060611 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
