# error_rms_vs_time.png from results.json of bench/experiments/samples_cornell.json (radiosity bench); redraw: gnuplot error_rms_vs_time.gp
if (!exists("outfile")) outfile = "error_rms_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box, 120 mm patches: RMS error against solve time (labels: R)"
set xlabel "solve time (s)"
set ylabel "RMS error / mean B"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
0.441814142 0.174435619 "32"
0.486246265 0.0937140995 "64"
0.564899248 0.0717935657 "128"
0.924551777 0.069034331 "256"
EOD
$s1 << EOD
1.68165143 0.082771847 "32"
1.77161932 0.0409531527 "64"
2.03156126 0.0285024136 "128"
3.3644503 0.0272404233 "256"
EOD
$s2 << EOD
6.50481475 0.0392993508 "32"
7.17511226 0.0183139019 "64"
8.5558636 0.0111674964 "128"
13.5438517 0.0095188967 "256"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
