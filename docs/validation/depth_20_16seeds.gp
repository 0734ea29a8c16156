set terminal pngcairo size 900,600 font ",11"
set output 'depth_20_16seeds.png'
set title "20^3 Table I, 16 seeds each: final crack profile by decision rule"
set xlabel 'depth z [cm]'
set ylabel 'broken springs per layer at t = 200 h (mean ± s.e.)'
set key top right
set grid
set xrange [0:1.5]
plot 'depth_20_16seeds.1.tsv' using ($1 + 0.004 * (1 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'exact (16 seeds)', 'depth_20_16seeds.2.tsv' using ($1 + 0.004 * (2 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'fast, tol\_decision 0.01 (16 seeds)', 'depth_20_16seeds.3.tsv' using ($1 + 0.004 * (3 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'fast, tol\_decision 0.03 (default) (16 seeds)', 'depth_20_16seeds.4.tsv' using ($1 + 0.004 * (4 - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title 'fast, tol\_decision 0.1 (16 seeds)'
