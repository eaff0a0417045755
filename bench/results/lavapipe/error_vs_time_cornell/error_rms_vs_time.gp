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
13.0453048 0.640866301 "16"
14.7450763 0.256297059 "32"
15.4618669 0.0967568252 "64"
18.2091299 0.0557865804 "128"
23.3727124 0.0442789026 "256"
29.9821724 0.0423516436 "512"
EOD
$s1 << EOD
22.5124296 0.640080783 "16"
17.2925634 0.253090223 "32"
14.2866848 0.0883938075 "64"
15.1301908 0.0383035603 "128"
15.551592 0.0160782305 "256"
23.1970649 0.0103528036 "512"
EOD
$s2 << EOD
3.22735784 0.00785707902 "4"
5.69112995 0.00305900482 "16"
15.7422199 0.00142149738 "64"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle, \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "form_factors=raycast", \
     $s2 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 3 notitle
