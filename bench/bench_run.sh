#!/bin/sh
# bench_run.sh — cost of the coupled run by size (issue 13): one row per size with the
# wall time to t_end, the breaks, the seconds in step solves, window solves, cascade
# global solves, cache scans and outputs (run_stats.tsv), ms per break and the maximum
# resident memory. Sizes are N (an N^3 cube, 2.5 cm) or NXxNYxNZ (the paper's spacing
# L_z/N_z, L_x = N_x L_z/N_z, e.g. 100x100x50 = 5 x 5 x 2.5 cm).
# usage: bench/bench_run.sh BUILD T_END_H SIZE...   (env THREADS, default 2; MODE, default
#        fast: elastic.relax; EXTRA: more -s arguments; OUT: run directory prefix)
#   bench/bench_run.sh build 200 20 30 40 50 100x100x50
BUILD=${1:-build}; TEND=${2:-200}; shift 2
[ $# -gt 0 ] || set -- 20 30 40
THREADS=${THREADS:-2}; MODE=${MODE:-fast}; OUT=${OUT:-/tmp/dryfrac_bench_run}
# OpenMP wait policy: the runtime's default (threads spin briefly, then sleep) unless
# OMP_WAIT_POLICY is set. Alone on the machine the default is what a user gets and the
# fastest (2026-12-21, 100x100x50 stretches: passive 1.3-1.5x slower, its every fork
# wakes a sleeping thread); set OMP_WAIT_POLICY=passive beside other jobs, where
# spinning threads take their cores.
printf 'size\tmode\tthreads\tt_end_h\twall_s\tbreaks\tstep_s\twindow_s\tglobal_s\tscan_s\toutput_s\tms_per_break\tmax_rss_MB\n'
for S in "$@"; do
    case "$S" in
        *x*x*) NX=${S%%x*}; R=${S#*x}; NY=${R%%x*}; NZ=${R#*x} ;;
        *) NX=$S; NY=$S; NZ=$S ;;
    esac
    LX=$(echo "2.5 * $NX / $NZ" | bc -l); LY=$(echo "2.5 * $NY / $NZ" | bc -l)
    D=${OUT}_${S}_$MODE
    /usr/bin/time -f "%M" -o "$D.rss" $BUILD/dryfrac run -s lattice.N_x=$NX -s lattice.N_y=$NY -s lattice.N_z=$NZ \
        -s lattice.L_x=$LX -s lattice.L_y=$LY -s time.t_end_h=$TEND -s run.vtk_times= -s run.checkpoint_every_h=0 \
        -s run.threads=$THREADS -s elastic.relax=$MODE -s run.progress=off $EXTRA -o $D --force 2> "$D.err" ||
        { echo "$S failed: $(tail -1 "$D.err")"; continue; }
    awk -F'\t' -v S=$S -v M=$MODE -v TH=$THREADS -v T=$TEND -v RSS=$(cat "$D.rss") '{v[$1] = $2} END {
        printf "%s\t%s\t%d\t%g\t%.1f\t%d\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\t%.0f\n", S, M, TH, T, v["wall_s"], v["breaks"],
            v["wall_step_relax_s"], v["wall_box_s"], v["wall_global_cascade_s"], v["wall_scan_s"], v["wall_output_s"],
            v["breaks"] ? 1e3 * v["wall_s"] / v["breaks"] : 0, RSS / 1024 }' $D/run_stats.tsv
done
