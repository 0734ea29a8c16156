#!/bin/sh
# bench_onset.sh — two variants of the same stretch of a real run (issue 4): from the
# checkpoint in SRC, resume a copy as it is (label "fast") and a copy with one
# parameter line replaced (label "exact"; by default elastic.relax = exact) to
# simulated time UNTIL; print breaks, wall time, time per break and where the two
# sequences of breaks part.
# usage: bench/bench_onset.sh [BUILD] SRC UNTIL [threads] [FROM TO]
#   e.g. dryfrac run -s time.t_end_h=80 -o /tmp/r50 (SIGTERM it at ~76.2 h), then
#        bench/bench_onset.sh build /tmp/r50 76.4 1
#   the reference multigrid instead of the current-geometry one (the default):
#        bench/bench_onset.sh build /tmp/r50 76.4 2 'relax = fast' 'relax = fast
#        precond = reference'
BUILD=${1:-build}; SRC=$2; UNTIL=$3; THR=${4:-1}
FROM=${5:-relax = fast}; TO=${6:-relax = exact}
[ -n "$SRC" ] && [ -n "$UNTIL" ] || { echo "usage: $0 [BUILD] SRC UNTIL [threads] [FROM TO]"; exit 2; }
T=$(mktemp -d /tmp/dryfrac_onset.XXXXXX)
n0=$(wc -l < "$SRC/cracks.tsv")
for mode in fast exact; do
    cp -r "$SRC" "$T/$mode"
    sed -i "s/^threads *=.*/threads = $THR/" "$T/$mode/params.ini"
    [ $mode = exact ] && { $BUILD/bench/bench_ckpt_set "$T/$mode" "$FROM" "$TO" || exit 1; }
    s=$(date +%s.%N)
    OMP_WAIT_POLICY=passive $BUILD/dryfrac resume "$T/$mode" --until "$UNTIL" > /dev/null || exit 1
    e=$(date +%s.%N)
    nb=$(( $(wc -l < "$T/$mode/cracks.tsv") - n0 ))
    echo "$mode: $nb breaks to t = $UNTIL h in $(echo "$e - $s" | bc) s ($(echo "($e - $s) / $nb" | bc -l | cut -c1-6) s per break)"
    tail -n +$((n0 + 1)) "$T/$mode/cracks.tsv" | cut -f2-8 > "$T/$mode.seq"
done
first=$(paste "$T/fast.seq" "$T/exact.seq" | awk -F'\t' '{ if ($1$2$3$4$5$6$7 != $8$9$10$11$12$13$14) { print NR; exit } }')
sort "$T/fast.seq" > "$T/f.s"; sort "$T/exact.seq" > "$T/e.s"
echo "sequences part at break ${first:-never}; only fast: $(comm -23 "$T/f.s" "$T/e.s" | wc -l), only exact: $(comm -13 "$T/f.s" "$T/e.s" | wc -l)"
rm -rf "$T"
