# image_rms_vs_element_size.png from results.json of bench/experiments/image_error_cornell.json (radiosity bench); redraw: gnuplot image_rms_vs_element_size.gp
if (!exists("outfile")) outfile = "image_rms_vs_element_size.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: per-pixel RMS error against element size"
set xlabel "element size (mm)"
set ylabel "RMS relative error of Y"
set grid
set key outside right top
set logscale y 10
set xtics (5, 10, 15, 30)
set xrange [3.75:31.25]
$s0 << EOD
5 0.157465882 ""
10 0.0916407847 ""
15 0.0713622933 ""
30 0.102842354 ""
EOD
$s1 << EOD
5 0.0100916974 ""
10 0.0135518636 ""
15 0.0138309435 ""
30 0.0411993127 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "refinement=uniform", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "refinement=adaptive"
