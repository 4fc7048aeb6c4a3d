# Scaled tracking error against the certified balls (the paper's Figures 5-7).
# Variables: datafile (CSV from design_report), outfile (PNG), plottitle.
set terminal pngcairo size 900,560 font ",11"
set output outfile
set datafile separator ","
set title plottitle
set xlabel "t [s]"
set ylabel "||e_bar(t)||"
set logscale y
set format y "%.0e"
set termoption noenhanced
set grid
set key top right
plot datafile using 1:2 skip 1 with lines lw 2 title "simulated ||e_bar||", \
     datafile using 1:3 skip 1 with lines lw 2 dt 2 title "direct Lyapunov bound", \
     datafile using 1:4 skip 1 with lines lw 1 dt 3 title "its ultimate bound"
