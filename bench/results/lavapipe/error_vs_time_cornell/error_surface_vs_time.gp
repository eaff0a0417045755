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
13.0453048 0.0113611057 "16"
14.7450763 0.0112674942 "32"
15.4618669 0.013142378 "64"
18.2091299 0.0133711239 "128"
23.3727124 0.0132630125 "256"
29.9821724 0.0132977639 "512"
EOD
$s1 << EOD
22.5124296 0.0068015422 "16"
17.2925634 0.0113847318 "32"
14.2866848 0.00811345269 "64"
15.1301908 0.00756985944 "128"
15.551592 0.00731815135 "256"
23.1970649 0.00763826464 "512"
EOD
$s2 << EOD
3.22735784 0.000430858044 "4"
5.69112995 0.000408857063 "16"
15.7422199 7.1300383e-05 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
