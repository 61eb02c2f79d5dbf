# The plot of pipelines/error-vs-time.mk: one log-log panel per approximate stage, error against seconds.
#   gnuplot -e "dir='bench-out'; output='error-vs-time.png'; reference_k='12'" error-vs-time.gnuplot
set terminal pngcairo size 1500,1000 font "sans,11"
set output output
set datafile separator ","
set logscale xy
set grid
set key bottom left
set format y "10^{%L}"
set format x "10^{%L}"
set xlabel "seconds"
set multiplot layout 2,3 title "Error against run time (umbra-bench, this machine)"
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
set ylabel "mean absolute error against 32 x 32"
plot only("render-supersampling.csv", "uniform") using 4:5 with linespoints lw 2 pt 7 title "k x k", \
     "" using 4:5:(sprintf("k=%d", $2)) with labels offset 1.5,0.8 notitle, \
     only("render-supersampling.csv", "adaptive") using 4:5 with linespoints lw 2 pt 5 title "adaptive, most k", \
     "" using 4:5:(sprintf("%d", $2)) with labels offset 1.2,-0.8 notitle

set key center right
set title "RPC fit to a pushbroom sensor (grid x heights)"
set ylabel "RMS check error (px)"
plot only("rpc-fit.csv", "ideal") using 5:6 with points pt 7 title "ideal sensor", \
     only("rpc-fit.csv", "roll jitter 1 urad at 50 Hz") using 5:6 with points pt 5 title "roll jitter 1 µrad at 50 Hz"

set key bottom left
set title "lens undistortion, by tolerance (labels: OPENCV)"
set xlabel "ns per ray"
set ylabel "largest ray error against converged (px; 0 at 10^{-12})"
zero(v) = v > 0 ? v : 1e-12
plot for [m in "OPENCV FULL_OPENCV OPENCV_FISHEYE FOV"] only("undistortion.csv", m) using 3:(zero($6)) \
       with linespoints lw 2 title m noenhanced, \
     only("undistortion.csv", "OPENCV") using 3:(zero($6)):(sprintf("%g", $2)) with labels offset 3,0 font ",8" \
       notitle

set key at graph 0.97, graph 0.45 right
set title "RPC localization, tolerance 0.1 to 10^{-13} px (fitted RPC, 1000 x 1000)"
set xlabel "µs per point"
set ylabel "largest ground error against converged (m; 0 at 10^{-12})"
plot only("rpc-localization.csv", "centre") using 3:(zero($6)) with linespoints lw 2 pt 7 title "from the RPC's centre: 2-3 iterations", \
     only("rpc-localization.csv", "grid") using 3:(zero($6)) with linespoints lw 2 pt 5 \
       title "from a start grid (RpcSensor): 1-2"
unset multiplot
