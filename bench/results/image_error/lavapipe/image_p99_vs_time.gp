# image_p99_vs_time.png from results.json of bench/experiments/image_error_cornell.json (radiosity bench); redraw: gnuplot image_p99_vs_time.gp
if (!exists("outfile")) outfile = "image_p99_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: 99th percentile per-pixel error against bake time (labels: element size, mm)"
set xlabel "whole bake without outputs (s)"
set ylabel "p99 of |relative error of Y|"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
1.04532962 0.396535364 "30"
1.38698374 0.244003082 "15"
1.69480062 0.246380591 "10"
3.53827285 0.347621173 "5"
EOD
$s1 << EOD
1.16433077 0.126135518 "30"
1.94166014 0.0576120138 "15"
3.33184488 0.0568641076 "10"
13.1774809 0.0521795063 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
