#!/bin/sh
# bench_run_modes.sh — the physics choices side by side on one lattice: tension
# (default) vs magnitude breaking, force tolerance vs the paper's energy rule
# (elastic.stop = energy, tol_energy 1e-4). Prints breaks, first break, front depth
# then, deepest break, the crack_d exponent, and the overlap of the broken sets.
# usage: bench/bench_run_modes.sh [BUILD] N [seed]
BUILD=${1:-build}; N=${2:-12}; SEED=${3:-1}
B=/tmp/dryfrac_modes_$N
G="-s lattice.N_x=$N -s lattice.N_y=$N -s lattice.N_z=$N -s run.seed=$SEED -s run.vtk_times= -s run.checkpoint_every_h=0 -s run.threads=${THREADS:-1}"
printf 'case\tbreaks\tfirst_break_h\tfront_cm_at_first\tdeepest_Z\tcompressive\talpha\talpha_err\twall_s\tcommon_with_tension\n'
for c in tension magnitude energy; do
    case $c in
    tension) X="" ;; magnitude) X="-s fracture.mode=magnitude" ;; energy) X="-s elastic.stop=energy" ;;
    esac
    $BUILD/dryfrac run $G $X -o $B/$c --force 2> /dev/null || { echo "$c failed"; continue; }
    $BUILD/dryfrac figures $B/$c > /dev/null 2>&1
    awk -F'\t' 'NR > 1 {print $3" "$4" "$5" "$6" "$7" "$8}' $B/$c/cracks.tsv | sort > $B/$c.set
    common=$(comm -12 $B/tension.set $B/$c.set | wc -l)
    t1=$(awk -F'\t' 'NR > 1 && $1 > 0 {print $1; exit}' $B/$c/cracks.tsv)
    fr=$(awk -F'\t' -v t=$t1 'NR > 1 && $1 >= t {print $2; exit}' $B/$c/front.tsv)
    awk -F'\t' -v c=$c -v t1=$t1 -v fr=$fr -v cm=$common -v fit="$(tail -1 $B/$c/figures/crack_d_fit.tsv)" \
        -v w="$(awk -F'\t' '$1 == "wall_s" {print $2}' $B/$c/run_stats.tsv)" \
        'NR > 1 {n++; if ($5 + ($8 < 0 ? -1 : 0) > d) d = $5; if ($9 < 0) comp++}
         END {split(fit, f, "\t"); printf "%s\t%d\t%s\t%s\t%d\t%d\t%s\t%s\t%s\t%d\n", c, n, t1, fr, d, comp, f[3], f[4], w, cm}' $B/$c/cracks.tsv
done
