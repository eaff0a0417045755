# error_rms_vs_time.png from results.json of bench/experiments/error_vs_time_cornell.json (radiosity bench); redraw: gnuplot error_rms_vs_time.gp
if (!exists("outfile")) outfile = "error_rms_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: RMS error over elements against solve time (labels: R, or shadow rays)"
set xlabel "solve time (s)"
set ylabel "RMS error / mean B"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
3.50642966 0.639107971 "16"
3.46374013 0.256509389 "32"
3.64559527 0.0968152667 "64"
3.70581345 0.0558431785 "128"
4.90589415 0.0443149924 "256"
9.67710765 0.0423813997 "512"
EOD
$s1 << EOD
3.57804871 0.638441327 "16"
3.58130626 0.253164496 "32"
3.45336198 0.0884349702 "64"
3.71006497 0.0383903231 "128"
4.91329551 0.0161651939 "256"
9.59662911 0.0104444571 "512"
EOD
$s2 << EOD
2.18617586 0.00785707902 "4"
3.78305989 0.00305900482 "16"
11.2160618 0.00142149738 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
