# The plot of pipelines/error-vs-time.mk: one log-log panel per approximate stage, error against seconds.
#   gnuplot -e "dir='bench-out'; output='error-vs-time.png'; reference_k='12'" error-vs-time.gnuplot
set terminal pngcairo size 1500,500 font "sans,11"
set output output
set datafile separator ","
set logscale xy
set grid
set key bottom left
set format y "10^{%L}"
set format x "10^{%L}"
set xlabel "seconds"
set multiplot layout 1,3 title "Error against run time (umbra-bench, this machine)"
csv(name) = dir . "/" . name
only(name, mode) = sprintf("< awk -F, 'NR > 1 && $1 == \"%s\"' %s", mode, csv(name))

set key top right
set title "item buffer supersampling (1280 x 960, 80k faces)"
set ylabel sprintf("share of pixels whose face differs from k = %s", reference_k)
plot only("item-buffer-supersampling.csv", "uniform") using 3:($4 > 0 ? $4 : 1/0) with linespoints lw 2 pt 7 title "k x k", \
     "" using 3:($4 > 0 ? $4 : 1/0):(sprintf("k=%d", $2)) with labels offset 1.5,0.8 notitle, \
     only("item-buffer-supersampling.csv", "adaptive") using 3:($4 > 0 ? $4 : 1e-6) with points pt 9 ps 2 \
       title "adaptive, most k (none differing: at 10^{-6})"

set key bottom left
set title "renderer supersampling (320 x 240, two-tone texture)"
set ylabel "mean absolute error against 16 x 16"
plot only("render-supersampling.csv", "uniform") using 4:5 with linespoints lw 2 pt 7 title "k x k", \
     "" using 4:5:(sprintf("k=%d", $2)) with labels offset 1.5,0.8 notitle, \
     only("render-supersampling.csv", "adaptive") using 4:5 with linespoints lw 2 pt 5 title "adaptive, most k", \
     "" using 4:5:(sprintf("%d", $2)) with labels offset 1.2,-0.8 notitle

set key center right
set title "RPC fit to a pushbroom sensor (grid x heights)"
set ylabel "RMS check error (px)"
plot only("rpc-fit.csv", "ideal") using 5:6 with points pt 7 title "ideal sensor", \
     only("rpc-fit.csv", "roll jitter 1 urad at 50 Hz") using 5:6 with points pt 5 title "roll jitter 1 µrad at 50 Hz"
unset multiplot
