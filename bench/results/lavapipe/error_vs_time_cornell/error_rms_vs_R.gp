# error_rms_vs_R.png from results.json of bench/experiments/error_vs_time_cornell.json (radiosity bench); redraw: gnuplot error_rms_vs_R.gp
if (!exists("outfile")) outfile = "error_rms_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Cornell box: RMS error over elements against hemicube size"
set xlabel "hemicube resolution R"
set ylabel "RMS error / mean B"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 0.639107971 ""
32 0.256509389 ""
64 0.0968152667 ""
128 0.0558431785 ""
256 0.0443149924 ""
512 0.0423813997 ""
EOD
$s1 << EOD
16 0.638441327 ""
32 0.253164496 ""
64 0.0884349702 ""
128 0.0383903231 ""
256 0.0161651939 ""
512 0.0104444571 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "form_factors=hemicube", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "form_factors=hybrid"
