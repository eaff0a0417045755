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
0.092914811 0.00759597412 "16"
0.129425483 0.0113310516 "32"
0.153426033 0.013569732 "64"
0.184638567 0.0135053999 "128"
0.282011359 0.0133711507 "256"
0.526664737 0.0134141864 "512"
EOD
$s1 << EOD
0.155526735 0.00664274751 "16"
0.194794221 0.0115095986 "32"
0.231387605 0.00779144449 "64"
0.258423215 0.0076186773 "128"
0.357993663 0.00732350917 "256"
0.617446311 0.0076433356 "512"
EOD
$s2 << EOD
0.73901668 0.000430858044 "4"
1.20104168 0.000408857063 "16"
3.35263215 7.1300383e-05 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
