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
3.42581184 0.397107934 "30"
6.01284231 0.242922666 "15"
11.078147 0.24656547 "10"
33.2314092 0.347595834 "5"
EOD
$s1 << EOD
2.91720212 0.126146087 "30"
7.23497956 0.0584153949 "15"
14.8508564 0.0578551882 "10"
55.2769128 0.0558555544 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
