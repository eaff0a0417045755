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
1.04085991 0.396535364 "30"
1.33392666 0.244003082 "15"
1.82460914 0.246380591 "10"
3.84284872 0.347621173 "5"
EOD
$s1 << EOD
1.18510387 0.125792282 "30"
1.83469434 0.0578401285 "15"
2.71308248 0.0569373347 "10"
10.7036356 0.0525092055 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
