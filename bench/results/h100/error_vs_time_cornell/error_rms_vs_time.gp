# error_rms_vs_time.png from results.json of bench/experiments/error_vs_time_cornell.json (radiosity bench); redraw: gnuplot error_rms_vs_time.gp
if (!exists("outfile")) outfile = "error_rms_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: RMS error over elements against solve time (labels: R, or shadow rays)"
set xlabel "solve time (s)"
set ylabel "RMS error / mean B"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
0.092914811 0.639435193 "16"
0.129425483 0.25640561 "32"
0.153426033 0.0966187138 "64"
0.184638567 0.0558649413 "128"
0.282011359 0.0443149463 "256"
0.526664737 0.0423825338 "512"
EOD
$s1 << EOD
0.155526735 0.638355606 "16"
0.194794221 0.253048717 "32"
0.231387605 0.088270449 "64"
0.258423215 0.0384207117 "128"
0.357993663 0.0161650139 "256"
0.617446311 0.010446252 "512"
EOD
$s2 << EOD
0.73901668 0.00785707902 "4"
1.20104168 0.00305900482 "16"
3.35263215 0.00142149738 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
