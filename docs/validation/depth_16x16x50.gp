set terminal pngcairo size 900,600 font ",11"
set output 'depth_16x16x50.png'
set title "16x16x50 (a0 = 0.05 cm, 0.8 cm wide), 8 seeds per rule"
set xlabel 'depth z [cm]'
set ylabel 'broken springs per layer at t = 200 h (mean ± s.e.)'
set key top right
set grid
set xrange [0:1.0]
plot 'depth_16x16x50.1.tsv' using ($1 + 0.004 * (1 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'certified (8 seeds)', 'depth_16x16x50.2.tsv' using ($1 + 0.004 * (2 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'fast, tol 0.01 F_c (default) (8 seeds)'
