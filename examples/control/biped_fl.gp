# Output state trajectories of the biped closed loop (the paper's Figures 3 and 4).
# Variables: datafile (CSV from biped_fl), outfile (PNG), plottitle.
set terminal pngcairo size 900,560 font ",11"
set output outfile
set datafile separator ","
set title plottitle
set xlabel "t [s]"
set ylabel "joint angle [rad]"
set grid
set key top right
plot for [i=2:6] datafile using 1:i skip 1 with lines lw 2 title sprintf("th%d", i-1)
