# error_rms_vs_cpu.png from results.json of bench/experiments/error_vs_time_cornell.json (radiosity bench); redraw: gnuplot error_rms_vs_cpu.gp
if (!exists("outfile")) outfile = "error_rms_vs_cpu.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: RMS error over elements against process CPU time"
set xlabel "process CPU time, all threads (s)"
set ylabel "RMS error / mean B"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
4.036816 0.639107971 "16"
4.1015975 0.256509389 "32"
4.497397 0.0968152667 "64"
5.126855 0.0558431785 "128"
7.8575785 0.0443149924 "256"
17.4778815 0.0423813997 "512"
EOD
$s1 << EOD
4.0937745 0.638441327 "16"
4.2024135 0.253164496 "32"
4.2928025 0.0884349702 "64"
5.132436 0.0383903231 "128"
7.9677025 0.0161651939 "256"
17.3207895 0.0104444571 "512"
EOD
$s2 << EOD
4.2420645 0.00785707902 "4"
7.403822 0.00305900482 "16"
22.1770815 0.00142149738 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
