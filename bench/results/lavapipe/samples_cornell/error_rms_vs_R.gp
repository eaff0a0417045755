# error_rms_vs_R.png from results.json of bench/experiments/samples_cornell.json (radiosity bench); redraw: gnuplot error_rms_vs_R.gp
if (!exists("outfile")) outfile = "error_rms_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box, 120 mm patches: RMS error against hemicube size, per hemicubes per shooter"
set xlabel "hemicube resolution R"
set ylabel "RMS error / mean B"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (32, 64, 128, 256)
set xrange [26.6666667:307.2]
$s0 << EOD
32 0.174435619 ""
64 0.0937140995 ""
128 0.0717935657 ""
256 0.069034331 ""
EOD
$s1 << EOD
32 0.082771847 ""
64 0.0409531527 ""
128 0.0285024136 ""
256 0.0272404233 ""
EOD
$s2 << EOD
32 0.0392993508 ""
64 0.0183139019 ""
128 0.0111674964 ""
256 0.0095188967 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16"
