#!/bin/sh
# bench_run_compare.sh — the fast cascade (local windows + gap rule) against the
# exact reference path (elastic.relax = exact: global re-equilibration to tol_force
# after every break), same parameters and seeds (L_z = 2.5 cm, a0 = 2.5 cm / NZ): broken-spring sets (common / only
# one path) and per-depth final counts, next to the seed-to-seed scatter.
# usage: bench/bench_run_compare.sh [BUILD] NX NY NZ T_END SEEDS...
BUILD=${1:-build}; NX=$2; NY=$3; NZ=$4; TEND=$5; shift 5
[ $# -gt 0 ] || set -- 1 2 3
B=/tmp/dryfrac_cmp_${NX}x${NY}x${NZ}
G="-s lattice.N_x=$NX -s lattice.N_y=$NY -s lattice.N_z=$NZ -s lattice.L_x=$(awk -v a=$NX -v b=$NZ 'BEGIN{print 2.5*a/b}') -s lattice.L_y=$(awk -v a=$NY -v b=$NZ 'BEGIN{print 2.5*a/b}')"
G="$G -s time.t_end_h=$TEND -s run.vtk_times= -s run.checkpoint_every_h=0 -s run.threads=${THREADS:-1}"
for s in "$@"; do
    for m in fast exact; do
        $BUILD/dryfrac run $G -s run.seed=$s -s elastic.relax=$m -o $B/$m.$s --force 2> /dev/null || echo "run $m seed $s failed"
    done
    key() { awk -F'\t' 'NR > 1 {print $3" "$4" "$5" "$6" "$7" "$8}' "$1" | sort; }
    key $B/fast.$s/cracks.tsv > $B/f.$s; key $B/exact.$s/cracks.tsv > $B/e.$s
    common=$(comm -12 $B/f.$s $B/e.$s | wc -l); fo=$(comm -23 $B/f.$s $B/e.$s | wc -l); eo=$(comm -13 $B/f.$s $B/e.$s | wc -l)
    first=$(awk -F'\t' 'NR == FNR {if (FNR > 1) a[FNR] = $3" "$4" "$5" "$6" "$7" "$8; next}
                       FNR > 1 && a[FNR] != $3" "$4" "$5" "$6" "$7" "$8 {print FNR - 1; exit}' $B/fast.$s/cracks.tsv $B/exact.$s/cracks.tsv)
    wf=$(awk -F'\t' '$1 == "wall_s" {print $2}' $B/fast.$s/run_stats.tsv); we=$(awk -F'\t' '$1 == "wall_s" {print $2}' $B/exact.$s/run_stats.tsv)
    printf 'seed %s: fast %d breaks (%.0f s), exact %d breaks (%.0f s); common %d, fast-only %d, exact-only %d; first differing row %s\n' \
        $s $(wc -l < $B/f.$s) $wf $(wc -l < $B/e.$s) $we $common $fo $eo "${first:-none}"
done
# per-depth final cumulative counts: mean over seeds for each path, and seed-to-seed std
echo "Z  fast_mean  exact_mean  |fast-exact|  seed_std(fast)"
for m in fast exact; do
    for s in "$@"; do awk -F'\t' -v T=$TEND 'NR > 1 && $1 == T {print $2, $4}' $B/$m.$s/depth_stats.tsv; done > $B/depth.$m
done
awk 'FNR == 1 {f++} f == 1 {n[$1]++; s[$1] += $2; q[$1] += $2 * $2} f == 2 {e[$1] += $2; ne[$1]++}
     END {for (z = 0; z in n; z++) {m = s[z] / n[z]; sd = n[z] > 1 ? sqrt((q[z] - n[z] * m * m) / (n[z] - 1)) : 0;
          me = e[z] / ne[z]; d = m - me; if (d < 0) d = -d; if (m > 0 || me > 0) printf "%d  %.1f  %.1f  %.1f  %.1f\n", z, m, me, d, sd}}' \
    $B/depth.fast $B/depth.exact
