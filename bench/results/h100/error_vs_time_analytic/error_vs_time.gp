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
0.023599819 0.0136290154 "8"
0.024765675 0.00112914687 "16"
0.03140948 0.000185352973 "32"
0.032070487 0.000955629628 "64"
0.040789069 0.000910220625 "128"
0.074937589 0.00095318248 "256"
0.201626886 0.000961728827 "512"
EOD
$s1 << EOD
0.028496411 0.0136290154 "8"
0.026680321 0.00112914687 "16"
0.032686115 0.000185352973 "32"
0.036109277 0.000955629628 "64"
0.044405951 0.000910220625 "128"
0.076835753 0.00095318248 "256"
0.202323282 0.000961728827 "512"
EOD
$s2 << EOD
0.126795323 0.000380060611 "1"
0.133071417 0.000380060611 "4"
0.185758586 0.000380060611 "16"
0.524548703 0.000380060611 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
