# The speed-accuracy trade, error side: R of the uniform cylinder against
# rho_e l / A for each surface model and electrode definition, per element
# count and seed (packed rows and FCC-lattice rows).
#   gnuplot benchmarks/plot_tradeoff.gp     (after bench_tradeoff count and lattice)
# Reads benchmarks/results/tradeoff_count.csv and tradeoff_lattice.csv,
# writes benchmarks/results/tradeoff_count.png.
set datafile separator ","
set terminal pngcairo size 1000,650 font ",11"
set output "benchmarks/results/tradeoff_count.png"
set logscale x
set xlabel "elements"
set ylabel "error on R against rho_e l / A (%)"
set title "Uniform cylinder: surface model and electrodes (packed: points; FCC lattices: open squares)"
set grid
set key outside right
set xrange [700:2e6]
pick(s, e, col) = (strcol(4) eq s && strcol(5) eq e) ? column(col) : NaN
lat(s, e, col) = (strcol(3) eq s && strcol(4) eq e) ? column(col) : NaN
c = "benchmarks/results/tradeoff_count.csv"
l = "benchmarks/results/tradeoff_lattice.csv"
plot c skip 1 using 1:(pick("table", "centres", 8)) with points pt 7 lc rgb "#1f77b4" title "table, centres", \
     c skip 1 using 1:(pick("table", "faces", 8)) with points pt 9 lc rgb "#17becf" title "table, faces", \
     c skip 1 using 1:(pick("voronoi", "centres", 8)) with points pt 7 lc rgb "#d62728" title "Laguerre, centres", \
     c skip 1 using 1:(pick("voronoi", "faces", 8)) with points pt 9 lc rgb "#2ca02c" title "Laguerre, faces", \
     l skip 1 using 1:(lat("table", "centres", 7)) with points pt 4 ps 1.5 lc rgb "#1f77b4" notitle, \
     l skip 1 using 1:(lat("table", "faces", 7)) with points pt 4 ps 1.5 lc rgb "#17becf" notitle, \
     l skip 1 using 1:(lat("voronoi", "centres", 7)) with points pt 4 ps 1.5 lc rgb "#d62728" notitle, \
     l skip 1 using 1:(lat("voronoi", "faces", 7)) with points pt 4 ps 1.5 lc rgb "#2ca02c" notitle, \
     0 with lines lc rgb "black" notitle
