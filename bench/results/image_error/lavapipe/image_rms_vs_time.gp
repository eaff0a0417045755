# image_rms_vs_time.png from results.json of bench/experiments/image_error_cornell.json (radiosity bench); redraw: gnuplot image_rms_vs_time.gp
if (!exists("outfile")) outfile = "image_rms_vs_time.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: per-pixel RMS error (interior, noise-corrected) against bake time (labels: element size, mm)"
set xlabel "whole bake without outputs (s)"
set ylabel "RMS relative error of Y"
set grid
set key outside right top
set logscale x 10
set logscale y 10
$s0 << EOD
3.42581184 0.102951934 "30"
6.01284231 0.0710348206 "15"
11.078147 0.0920552497 "10"
33.2314092 0.157676201 "5"
EOD
$s1 << EOD
2.91720212 0.0415276066 "30"
7.23497956 0.0142431573 "15"
14.8508564 0.0138421546 "10"
55.2769128 0.0107766101 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
