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
0.014210618 0.175102264 "32"
0.014740418 0.0937115251 "64"
0.021683391 0.0717919052 "128"
0.040962672 0.0690352994 "256"
EOD
$s1 << EOD
0.048459781 0.082769591 "32"
0.051016542 0.0409402137 "64"
0.067261233 0.0285020933 "128"
0.141061599 0.0272417177 "256"
EOD
$s2 << EOD
0.133365317 0.0393052272 "32"
0.144994797 0.0183029831 "64"
0.210261205 0.0111666129 "128"
0.514385667 0.00952130809 "256"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
