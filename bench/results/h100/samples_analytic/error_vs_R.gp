# error_vs_R.png from results.json of bench/experiments/samples_analytic.json (radiosity bench); redraw: gnuplot error_vs_R.gp
if (!exists("outfile")) outfile = "error_vs_R.png"
set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced
set output outfile
set title "Parallel squares, 0.25 patches: error against hemicube size, per hemicubes per shooter"
set xlabel "hemicube resolution R"
set ylabel "relative error of the receiver's mean B"
set grid
set key outside right top
set logscale x 2
set logscale y 10
set xtics (16, 32, 64, 128, 256, 512)
set xrange [13.3333333:614.4]
$s0 << EOD
16 0.00798293177 ""
32 0.0106844097 ""
64 0.00991149736 ""
128 0.0102111387 ""
256 0.0101641833 ""
512 0.0101642985 ""
EOD
$s1 << EOD
16 0.00757129696 ""
32 0.00141631255 ""
64 0.0026645391 ""
128 0.00287524604 ""
256 0.00294543206 ""
512 0.00295649691 ""
EOD
$s2 << EOD
16 0.000833283864 ""
32 0.000302082225 ""
64 0.000962787859 ""
128 0.00113056924 ""
256 0.00116527246 ""
512 0.00118481549 ""
EOD
plot $s0 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 1 title "hemicube_samples=1", \
     $s1 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 2 title "hemicube_samples=4", \
     $s2 using 1:2 with linespoints lw 2 pt 7 ps 1.2 lc 3 title "hemicube_samples=16"
