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
0.009231906 0.00798293177 "16"
0.00970025 0.0106844097 "32"
0.012253353 0.00991149736 "64"
0.020885354 0.0102111387 "128"
0.059037637 0.0101641833 "256"
0.19922641 0.0101642988 "512"
EOD
$s1 << EOD
0.025715686 0.00757129696 "16"
0.029838866 0.00141631255 "32"
0.032821212 0.00265714518 "64"
0.059779948 0.00287524604 "128"
0.181475386 0.0029450978 "256"
0.676767113 0.00295659246 "512"
EOD
$s2 << EOD
0.09533007 0.000853414915 "16"
0.118430578 0.000302082807 "32"
0.135351064 0.000962830388 "64"
0.203871616 0.00113056924 "128"
0.652560198 0.00116539205 "256"
2.46806841 0.00118486588 "512"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
