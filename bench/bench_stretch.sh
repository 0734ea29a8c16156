#!/bin/sh
# bench_stretch.sh — variants of one stretch of a real run, side by side in one run
# of this script (issue 13): from the checkpoint of run directory SRC, copies are
# resumed to simulated time UNTIL at the same time (one thread each, so that they
# share whatever else loads the machine), each with its own change:
#   a variant is "relax=MODE" (resume --relax MODE) or "FROM_LINE|TO_LINE" (a
#   params.ini line replaced in the run and its checkpoint by bench_ckpt_set),
#   or "-" (as it is). Prints per variant: breaks, user and wall seconds, ms of
#   user time per break (user time is less sensitive than wall time to the load).
# usage: bench/bench_stretch.sh BUILD SRC UNTIL VARIANT...
#   bench/bench_stretch.sh build out/f50_80 80.3 - 'precond = auto|precond = reference' relax=certified
BUILD=$1; SRC=$2; UNTIL=$3; shift 3
[ -n "$SRC" ] && [ -n "$UNTIL" ] && [ $# -gt 0 ] || { echo "usage: $0 BUILD SRC UNTIL VARIANT..."; exit 2; }
T=$(mktemp -d /tmp/dryfrac_stretch.XXXXXX)
n0=$(wc -l < "$SRC/cracks.tsv")
i=0
for v in "$@"; do
    i=$((i + 1))
    d="$T/v$i"
    cp -r "$SRC" "$d"
    sed -i "s/^threads *=.*/threads = 1/" "$d/params.ini"
    extra=""
    case "$v" in
        -) ;;
        relax=*) extra="--relax ${v#relax=}" ;;
        *\|*) $BUILD/bench/bench_ckpt_set "$d" "${v%%|*}" "${v#*|}" || exit 1 ;;
    esac
    ( OMP_WAIT_POLICY=passive /usr/bin/time -f "%U %e" -o "$d.time" $BUILD/dryfrac resume "$d" --until "$UNTIL" $extra \
        > "$d.out" 2>&1; echo $? > "$d.rc" ) &
done
wait
i=0
for v in "$@"; do
    i=$((i + 1))
    d="$T/v$i"
    nb=$(( $(wc -l < "$d/cracks.tsv") - n0 ))
    read u w < "$d.time"
    echo "$v: exit $(cat "$d.rc"), $nb breaks to t = $UNTIL h, user $u s, wall $w s, $(echo "1000 * $u / ($nb + 0.000001)" | bc -l | cut -c1-6) ms user per break"
done
rm -rf "$T"
