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
12.2781015 0.640866301 "16"
13.506078 0.256297059 "32"
14.914503 0.0967568252 "64"
14.791093 0.0557865804 "128"
17.4311995 0.0442789026 "256"
27.3349215 0.0423516436 "512"
EOD
$s1 << EOD
12.831935 0.640080783 "16"
13.655633 0.253090223 "32"
14.895265 0.0883938075 "64"
15.6395995 0.0383035603 "128"
18.74301 0.0160782305 "256"
30.207758 0.0103528036 "512"
EOD
$s2 << EOD
4.3798325 0.00785707902 "4"
7.586833 0.00305900482 "16"
22.072951 0.00142149738 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
