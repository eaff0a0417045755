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
1.10192765 0.174426684 "32"
1.13193106 0.0936897633 "64"
1.31930663 0.0717653194 "128"
2.26831936 0.0689778663 "256"
EOD
$s1 << EOD
4.02087106 0.0827677715 "32"
4.29874952 0.0409446963 "64"
5.14503978 0.0285030627 "128"
7.9703877 0.0272349958 "256"
EOD
$s2 << EOD
16.7209657 0.0392996176 "32"
17.8508113 0.0183093806 "64"
20.1682257 0.0111723915 "128"
31.3279873 0.00952017637 "256"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
