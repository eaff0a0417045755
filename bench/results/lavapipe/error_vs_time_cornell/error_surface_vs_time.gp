# error_surface_vs_time.png from results.json of bench/experiments/error_vs_time_cornell.json (radiosity bench); redraw: gnuplot error_surface_vs_time.gp
if (!exists("outfile")) outfile = "error_surface_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: worst surface's relative error of mean B against solve time"
set xlabel "solve time (s)"
set ylabel "max over surfaces of relative error"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
3.50642966 0.00795496705 "16"
3.46374013 0.0113643875 "32"
3.64559527 0.0131625829 "64"
3.70581345 0.0135110669 "128"
4.90589415 0.0134149382 "256"
9.67710765 0.0134111876 "512"
EOD
$s1 << EOD
3.57804871 0.00674698798 "16"
3.58130626 0.0115399632 "32"
3.45336198 0.00807969924 "64"
3.71006497 0.00755819668 "128"
4.91329551 0.00732891795 "256"
9.59662911 0.00764133047 "512"
EOD
$s2 << EOD
2.18617586 0.000430858044 "4"
3.78305989 0.000408857063 "16"
11.2160618 7.1300383e-05 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
