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
0.015655475 0.00420953724 "8"
0.017276759 0.000365836397 "16"
0.019211936 0.00088093442 "32"
0.018833758 0.000398364497 "64"
0.031765157 0.000366364055 "128"
0.072978103 0.000365150321 "256"
0.234744791 0.000368362181 "512"
EOD
$s1 << EOD
0.026364314 0.00391484621 "8"
0.02524145 0.000608328075 "16"
0.02817221 0.00090640636 "32"
0.029029711 0.000344741282 "64"
0.038127701 0.000368490664 "128"
0.083086174 0.0003569899 "256"
0.245342731 0.000368366996 "512"
EOD
$s2 << EOD
0.122245511 0.000133028056 "1"
0.118928866 9.43386668e-05 "4"
0.14231343 9.43120145e-05 "16"
0.43792104 9.43345888e-05 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
