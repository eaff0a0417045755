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
2.2301452 0.102951934 "30"
4.20850318 0.0710348206 "15"
8.21107395 0.0920552497 "10"
24.8526367 0.157676201 "5"
EOD
$s1 << EOD
2.37150526 0.041466093 "30"
5.12868993 0.0152985816 "15"
10.0971911 0.0146853177 "10"
38.8554165 0.0144152156 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
