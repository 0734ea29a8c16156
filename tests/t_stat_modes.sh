#!/bin/sh
# t_stat_modes.sh — the fast rule against the exact reference, as statistics (issue 13):
# 10^3 Table I, seeds 1-6, elastic.relax = exact and = fast (the default,
# tol_decision 0.03), each a `dryfrac ensemble`; `dryfrac compare` must find every
# scalar metric (total breaks, onset, crack depth, alpha, cells per cross-section,
# breaks by 90/100/120/150 h) within 2 combined standard errors and the layer
# profile's chi2 at p >= 0.05 (exit 0). Deterministic for fixed seeds; not timed.
# A sanity check that the comparison can fail: fast against an ensemble with
# F_c 20 % higher must differ (exit 1).
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
T=$(mktemp -d /tmp/dryfrac_t_stat.XXXXXX)
trap 'rm -rf "$T"' EXIT
fail=0
S="-s lattice.N_x=10 -s lattice.N_y=10 -s lattice.N_z=10 -s run.threads=1 -s run.vtk_times= -s run.progress=off"
for m in exact fast; do
    $DRYFRAC ensemble $S -s elastic.relax=$m --seeds 1-6 --jobs 2 -o "$T/$m" > "$T/$m.log" 2>&1 ||
        { cat "$T/$m.log"; echo "FAIL: ensemble $m"; exit 1; }
done
$DRYFRAC compare "$T/exact" "$T/fast" > "$T/cmp.tsv" 2> "$T/cmp.err"
rc=$?
cat "$T/cmp.tsv" | grep -v '^layer_Z' ; cat "$T/cmp.err"
[ $rc -eq 0 ] || { echo "FAIL: fast vs exact differ (compare exit $rc)"; fail=1; }
$DRYFRAC ensemble $S -s elastic.F_c=0.0036 --seeds 1-6 --jobs 2 -o "$T/hard" > "$T/hard.log" 2>&1 ||
    { cat "$T/hard.log"; echo "FAIL: ensemble F_c = 0.0036"; exit 1; }
$DRYFRAC compare "$T/fast" "$T/hard" > "$T/cmp2.tsv" 2> "$T/cmp2.err"
rc=$?
[ $rc -eq 1 ] || { cat "$T/cmp2.tsv" "$T/cmp2.err"; echo "FAIL: a 20 % stronger F_c must be detected (compare exit $rc)"; fail=1; }
[ $fail -eq 0 ] && echo "t_stat_modes: ok"
exit $fail
