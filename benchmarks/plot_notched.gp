# The paper's Figures 6, 7 and 8 for ohmdem: the notched specimen against FEM.
#   gnuplot benchmarks/plot_notched.gp      (after bench_notched)
# Reads benchmarks/results/notched.csv and notched_profiles.csv, writes
# benchmarks/results/notched_errors.png (Figure 6: errors against the
# elements in the weakest section) and notched_profiles.png (Figures 7 and 8:
# potential and temperature along the axis, 10000 elements, and FEM).
set datafile separator ","
set terminal pngcairo size 900,600 font ",11"
set output "benchmarks/results/notched_errors.png"
set xlabel "elements in the weakest section (slice 4 mean radii thick)"
set ylabel "error against FEM (%)"
set title "Notched specimen, 1 V, 0.5 ms: ohmdem against FEM (paper: R 9.2 -> 6.7 %, T max 11.6 -> 7.6 %)"
set grid
set key top right
plot "benchmarks/results/notched.csv" skip 1 using 4:6 with linespoints pt 7 lc rgb "#1f77b4" title "resistance", \
     "" skip 1 using 4:8 with linespoints pt 5 lc rgb "#d62728" title "centre temperature rise", \
     "" skip 1 using 4:10 with linespoints pt 9 lc rgb "#2ca02c" title "maximum temperature rise", \
     0 with lines lc rgb "black" notitle

set output "benchmarks/results/notched_profiles.png"
set multiplot layout 1,2 title "Along the axis, 10000 elements (binned within 2 mean radii of the axis) and FEM"
set xlabel "z (mm)"
set ylabel "potential (V)"
set title "Figure 7: potential"
set key top right
plot "benchmarks/results/notched_profiles.csv" skip 1 using ($1*1e3):3 with points pt 7 lc rgb "#1f77b4" title "ohmdem", \
     "" skip 1 using ($1*1e3):5 with lines lw 2 lc rgb "black" title "FEM"
set ylabel "temperature (K)"
set title "Figure 8: temperature"
plot "benchmarks/results/notched_profiles.csv" skip 1 using ($1*1e3):4 with points pt 7 lc rgb "#d62728" title "ohmdem", \
     "" skip 1 using ($1*1e3):6 with lines lw 2 lc rgb "black" title "FEM"
unset multiplot
