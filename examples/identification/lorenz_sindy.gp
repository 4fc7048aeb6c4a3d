# Renders the true Lorenz trajectory against the identified SINDy model's (both by CVODE).
# Called as: gnuplot -e "prefix='DIR/name'; outfile='DIR/name_trajectory.png'" lorenz_sindy.gp
# Reads prefix_trajectory.csv (t, true_x, true_y, true_z, sindy_x, sindy_y, sindy_z).
set datafile separator ","
set terminal pngcairo size 1000,900 noenhanced
set output outfile
set multiplot layout 3,1 title "Lorenz: true (CVODE) vs identified SINDy model (CVODE)"
names = "x y z"
do for [i=1:3] {
  set ylabel word(names, i)
  if (i == 3) { set xlabel "t" }
  plot prefix."_trajectory.csv" every ::1 using 1:(column(1+i)) with lines lw 2 title "true", \
       "" every ::1 using 1:(column(4+i)) with lines lw 1 dt 2 title "identified"
}
unset multiplot
