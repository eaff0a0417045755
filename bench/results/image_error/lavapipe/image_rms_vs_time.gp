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
3.22024089 0.102951934 "30"
5.76994835 0.0710348206 "15"
11.5119201 0.0920552497 "10"
68.5293404 0.157676201 "5"
EOD
$s1 << EOD
6.12290728 0.054872442 "30"
14.8523837 0.0297654927 "15"
22.0594518 0.0223409229 "10"
95.2171995 0.0196658709 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
