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
0.0816895 0.639435193 "16"
0.118316 0.25640561 "32"
0.1413575 0.0966187138 "64"
0.160582 0.0558649413 "128"
0.18033 0.0443149463 "256"
0.2626005 0.0423825338 "512"
EOD
$s1 << EOD
0.327643 0.638355606 "16"
0.3602355 0.253048717 "32"
0.402257 0.088270449 "64"
0.397844 0.0384207117 "128"
0.4555905 0.0161650139 "256"
0.533974 0.010446252 "512"
EOD
$s2 << EOD
8.1075175 0.00785707902 "4"
14.636042 0.00305900482 "16"
45.921433 0.00142149738 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
