# Renders measured vs simulated output and the singular values of an identification run.
# Called as: gnuplot -e "prefix='DIR/name'; outputs='P'" plot_identification.gp (examples pass every
# variable as a string literal, so that no value can run gnuplot commands).
# Reads prefix_output.csv (k, y1..yp, yhat1..yhatp) and prefix_singular_values.csv (i, sigma_i).
outputs = outputs + 0  # the count, as a number
set datafile separator ","
set terminal pngcairo size 1000,400 * outputs noenhanced
set output prefix."_output.png"
set multiplot layout outputs,1
do for [i=1:outputs] {
  set title sprintf("output %d: measured vs simulated", i)
  set xlabel "sample"
  plot prefix."_output.csv" every ::1 using 1:(column(1+i)) with lines lw 1 title "measured", \
       "" every ::1 using 1:(column(1+outputs+i)) with lines lw 1 title "simulated"
}
unset multiplot
set terminal pngcairo size 700,450 noenhanced
set output prefix."_singular_values.png"
set title "singular values of W1 O W2"
set logscale y
set xlabel "index"
plot prefix."_singular_values.csv" every ::1 using 1:2 with linespoints pt 7 title "sigma_i"
