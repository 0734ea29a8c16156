set terminal pngcairo size 900,600 font ",11"
set output 'preonset_stress.png'
set title "50^3, Table I, seed 1: in-plane n.n. spring force before the onsets (periodic onset 69 h, free 76 h)"
set xlabel "depth z [cm]"
set ylabel "mean force of the unbroken x/y n.n. springs in the layer / F_c"
set key top right
set grid
set yrange [-0.4:1.0]
plot 'preonset.dat' u 1:2 w lp pt 7 ps 0.6 lw 2 t 'periodic, 68.5 h', \
     '' u 1:3 w l dt 2 lw 2 t 'periodic, 68.5 h, minus its linear fit in z', \
     '' u 1:4 w lp pt 5 ps 0.6 lw 2 t 'free, 68.5 h, interior (>= 12 nodes from the sides)', \
     '' u 1:6 w lp pt 9 ps 0.6 lw 2 t 'free, 75.5 h, interior', \
     '' u 1:7 w l lw 1 t 'free, 75.5 h, whole layer'
