# The study's plot: one panel per parameter, the DSM's MAE and RMSE (m, left axis) and the disparity's mean
# end-point error (px, right axis) against the parameter. gnuplot -e "table='study.tsv'; output='study.png'"
set terminal pngcairo size 1400,1000 font "sans,11"
set output output
set datafile separator "\t"
set key top left
set grid
set ylabel "DSM error (m)"
set y2label "disparity error (px)"
set y2tics
set ytics nomirror
set multiplot layout 2,2 title "Algorithm under test against the model: error per parameter"
panel(p, label) = sprintf("< awk -F'\\t' '$1 == \"%s\"' %s", p, table)
do for [p in "base-to-height sun-elevation noise jitter"] {
  set title p
  set xlabel (p eq "base-to-height" ? "base-to-height ratio" : p eq "sun-elevation" ? "sun elevation (degrees)" : \
              p eq "noise" ? "read noise sigma (DN)" : "roll jitter amplitude (microradians)")
  if (p eq "sun-elevation") { set xrange [*:*] reverse } else { set xrange [*:*] noreverse }
  plot panel(p, table) using 2:6 with linespoints lw 2 pt 7 title "DSM MAE", \
       "" using 2:7 with linespoints lw 2 pt 5 title "DSM RMSE", \
       "" using 2:10 with linespoints lw 2 pt 9 title "pyramid MAE", \
       "" using 2:3 axes x1y2 with linespoints lw 2 dt 2 pt 4 title "disparity EPE (px)"
}
unset multiplot
