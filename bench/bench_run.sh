#!/bin/sh
# bench_run.sh — cost of the coupled run (issue 4): wall time, breaks, relaxations,
# time per break and per step for lattices N^3 to t_end (default 200 h).
# usage: bench/bench_run.sh [BUILD] [t_end_h] N...   e.g. bench/bench_run.sh build 200 20 30 40
# Prints one table row per size from each run's run_stats.tsv; runs go to /tmp/dryfrac_bench_run_N.
BUILD=${1:-build}; TEND=${2:-200}; shift 2
[ $# -gt 0 ] || set -- 20 30 40
printf 'N\tt_end_h\twall_s\tsteps\tbreaks\trelax_step\trelax_box\trelax_global_cascade\tms_per_step_relax\tms_per_break\twall_water_s\n'
for N in "$@"; do
    D=/tmp/dryfrac_bench_run_$N
    $BUILD/dryfrac run -s lattice.N_x=$N -s lattice.N_y=$N -s lattice.N_z=$N -s time.t_end_h=$TEND \
        -s run.vtk_times= -s run.checkpoint_every_h=0 -s run.threads=${THREADS:-1} -o $D --force 2> /dev/null || { echo "N=$N failed"; continue; }
    awk -F'\t' -v N=$N -v T=$TEND '{v[$1] = $2} END {
        printf "%d\t%g\t%.1f\t%d\t%d\t%d\t%d\t%d\t%.1f\t%.2f\t%.1f\n", N, T, v["wall_s"], v["steps"], v["breaks"],
            v["relax_step"], v["relax_box"], v["relax_global_cascade"], 1e3 * v["wall_step_relax_s"] / v["steps"],
            v["breaks"] ? 1e3 * v["wall_cascade_s"] / v["breaks"] : 0, v["wall_water_s"] }' $D/run_stats.tsv
done
