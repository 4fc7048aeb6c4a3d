# Output of system (177) under the feedback-linearizing controller (the paper's Figure 8) and the error.
# Variables: datafile (CSV from atan_tracking), outfile (PNG).
set terminal pngcairo size 900,700 font ",11"
set output outfile
set datafile separator ","
set multiplot layout 2,1
set grid
set xlabel "t [s]"
set ylabel "y"
set title "System (177): y = x1 tracking y_d = -cos t under 0.8 sin 2t"
plot datafile using 1:2 skip 1 with lines lw 2 title "y", datafile using 1:3 skip 1 with lines dt 2 lw 2 title "y_d"
set title "tracking error"
set ylabel "y - y_d"
plot datafile using 1:4 skip 1 with lines lw 2 title "e"
unset multiplot
