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
0.013923927 0.0136290154 "8"
0.014494368 0.00112914687 "16"
0.018991083 0.000185352973 "32"
0.025874489 0.000955629628 "64"
0.036200001 0.000910220625 "128"
0.074128914 0.00095318248 "256"
0.202301167 0.000961728827 "512"
EOD
$s1 << EOD
0.018814668 0.0136290154 "8"
0.021427562 0.00112914687 "16"
0.025616501 0.000185352973 "32"
0.030160839 0.000955629628 "64"
0.042318295 0.000910220625 "128"
0.075622939 0.00095318248 "256"
0.207520644 0.000961728827 "512"
EOD
$s2 << EOD
0.112611014 0.000380060611 "1"
0.127602337 0.000380060611 "4"
0.178777517 0.000380060611 "16"
0.467741223 0.000380060611 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
