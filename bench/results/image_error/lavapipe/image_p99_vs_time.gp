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
2.56461771 0.397107934 "30"
4.70758141 0.242922666 "15"
8.321881 0.24656547 "10"
24.7759703 0.347595834 "5"
EOD
$s1 << EOD
2.39620638 0.118052302 "30"
5.04794448 0.06999554 "15"
9.5327375 0.0648289321 "10"
41.8635856 0.0650486864 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
