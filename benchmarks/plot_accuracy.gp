# The paper's Figure 4 beside ours: error of the uniform cylinder's resistance
# against rho_e l / A, per element count and seed.
#   gnuplot benchmarks/plot_accuracy.gp      (after bench_electric accuracy)
# Reads benchmarks/results/electric_accuracy.csv, writes
# benchmarks/results/electric_accuracy.png.
set datafile separator ","
set terminal pngcairo size 900,600 font ",11"
set output "benchmarks/results/electric_accuracy.png"
set logscale x
set xlabel "elements"
set ylabel "error on R against rho_e l / A (%)"
set title "Uniform cylinder r = 1 mm, l = 5 mm: ohmdem (3 seeds) and the paper (Table 3)"
set grid
set key top right
set xrange [700:120000]
plot "benchmarks/results/electric_accuracy.csv" skip 1 using 1:7 with points pt 7 ps 1.3 lc rgb "#1f77b4" title "ohmdem, each seed", \
     "" skip 1 using 1:12 with points pt 6 ps 1.3 lc rgb "#d62728" title "paper, each generation", \
     0 with lines lc rgb "black" notitle
