set terminal pngcairo size 900,600 font ",11"
set output 'depth_50_cert_vs_fast.png'
set title "50^3 Table I at 200 h: certified against fast"
set xlabel 'depth z [cm]'
set ylabel 'broken springs per layer at t = 200 h (mean ± s.e.)'
set key top right
set grid
set xrange [0:1.8]
plot 'depth_50_cert_vs_fast.1.tsv' using ($1 + 0.004 * (1 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'certified (2 seeds)', 'depth_50_cert_vs_fast.2.tsv' using ($1 + 0.004 * (2 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'fast, tol\_decision 0.03 (3 seeds)'
