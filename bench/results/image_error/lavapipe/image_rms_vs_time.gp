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
1.04085991 0.102842354 "30"
1.33392666 0.0713622933 "15"
1.82460914 0.0916407847 "10"
3.84284872 0.157465882 "5"
EOD
$s1 << EOD
1.18510387 0.0411993127 "30"
1.83469434 0.0138309435 "15"
2.71308248 0.0135518636 "10"
10.7036356 0.0100916974 "5"
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s0 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 1 notitle, \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive", \
     $s1 using 1:2:3 with labels offset char 0.6,0.7 font ",9" tc lt 2 notitle
