# error_vs_time.png from results.json of bench/experiments/samples_analytic.json (radiosity bench); redraw: gnuplot error_vs_time.gp
if (!exists("outfile")) outfile = "error_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Parallel squares, 0.25 patches: error against solve time (labels: R)"
set xlabel "solve time (s)"
set ylabel "relative error of the receiver's mean B"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
0.000623234 0.00798293177 "16"
0.000636171 0.0106844097 "32"
0.00061575 0.00991149736 "64"
0.001289928 0.0102111387 "128"
0.002405169 0.0101641833 "256"
0.008439834 0.0101642985 "512"
EOD
$s1 << EOD
0.001156354 0.00757129696 "16"
0.001120999 0.00141631255 "32"
0.001468088 0.0026645391 "64"
0.002712454 0.00287524604 "128"
0.008242545 0.00294543206 "256"
0.030733583 0.00295649691 "512"
EOD
$s2 << EOD
0.003659728 0.000833283864 "16"
0.003462192 0.000302082225 "32"
0.007010236 0.000962787859 "64"
0.012496582 0.00113056924 "128"
0.031850653 0.00116527246 "256"
0.128067641 0.00118481549 "512"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
