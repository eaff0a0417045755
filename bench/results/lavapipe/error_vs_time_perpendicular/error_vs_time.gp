# error_vs_time.png from results.json of bench/experiments/error_vs_time_perpendicular.json (radiosity bench); redraw: gnuplot error_vs_time.gp
if (!exists("outfile")) outfile = "error_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Perpendicular squares: relative error of the receiver's mean B against solve time"
set xlabel "solve time (s)"
set ylabel "relative error"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
0.566361343 0.00420953724 "8"
0.546486419 0.000739330949 "16"
0.70261475 0.000880934422 "32"
0.771488275 0.000398364495 "64"
0.901806429 0.000370962005 "128"
1.59832132 0.000365140013 "256"
4.86903534 0.000368372475 "512"
EOD
$s1 << EOD
0.534839625 0.00391484621 "8"
0.588026983 0.000608327984 "16"
0.695982756 0.000906406364 "32"
0.802314583 0.000344741258 "64"
0.854408159 0.000368490722 "128"
1.61523023 0.000356979791 "256"
4.83278 0.000368377292 "512"
EOD
$s2 << EOD
0.088961929 0.000133028056 "1"
0.111206355 9.43386668e-05 "4"
0.19089771 9.43120145e-05 "16"
0.607202963 9.43345888e-05 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
