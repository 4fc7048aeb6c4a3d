# Joint angles under the PID (the paper's Figure 9), with the FL loop (eps = 0.1) dashed for comparison.
# Variables: pidfile, flfile (CSV from biped_pid), outfile (PNG).
set terminal pngcairo size 900,560 font ",11"
set output outfile
set datafile separator ","
set title "Output trajectories: PID (solid) and feedback linearization, eps = 0.1 (dashed)"
set xlabel "t [s]"
set ylabel "joint angle [rad]"
set grid
set key top right
plot for [i=2:6] pidfile using 1:i skip 1 with lines lw 2 lc i-1 title sprintf("th%d PID", i-1), \
     for [i=2:6] flfile using 1:i skip 1 with lines lw 1 dt 2 lc i-1 title sprintf("th%d FL", i-1)
