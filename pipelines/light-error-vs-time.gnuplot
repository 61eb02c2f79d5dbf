# The plot of light-reference.mk error-vs-time: the light model's error against run time, as the bounces and the
# sky rays per sample grow (log-log).
#   gnuplot -e "csv='light-out/light-error-vs-time.csv'; output='light-error-vs-time.png'" light-error-vs-time.gnuplot
set terminal pngcairo size 1400,560 font "sans,11"
set output output
set datafile separator ","
set logscale xy
set grid
set key top right
set xlabel "seconds per sun (fit and albedo of 5 views, 6 renders of 320 x 240)"
set multiplot layout 1,2 title "The light model against Cycles: error against run time (this machine)"
rows(kind) = sprintf("< awk -F, 'NR > 1 && $1 ~ /%s/' %s", kind, csv)
set title "bounces (64 sky rays per sample; 0 = sky visibility only)"
set ylabel "median error"
plot rows("^\"(sky|bounce)") using 4:5 smooth unique with linespoints lw 2 pt 7 title "albedo MAE, shade", \
     "" using 4:5:(sprintf("%d", $2)) with labels offset 1.2,0.8 notitle, \
     rows("^\"(sky|bounce)") using 4:6 smooth unique with linespoints lw 2 pt 5 title "relit RMSE, shade", \
     rows("^\"(sky|bounce)") using 4:7 smooth unique with linespoints lw 2 pt 9 title "relit RMSE, was in shade"
set title "sky rays per sample (2 bounces)"
plot rows("^\"(rays|bounces2)") using 4:5 smooth unique with linespoints lw 2 pt 7 title "albedo MAE, shade", \
     "" using 4:5:(sprintf("%d", $3)) with labels offset 1.2,0.8 notitle, \
     rows("^\"(rays|bounces2)") using 4:6 smooth unique with linespoints lw 2 pt 5 title "relit RMSE, shade", \
     rows("^\"(rays|bounces2)") using 4:7 smooth unique with linespoints lw 2 pt 9 title "relit RMSE, was in shade"
unset multiplot
