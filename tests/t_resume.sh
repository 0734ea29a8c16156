#!/bin/sh
# t_resume.sh — `dryfrac resume` gives outputs identical bit for bit to an
# uninterrupted run: after SIGTERM (clean checkpoint, exit 6), after kill -9 at
# several moments between checkpoints (outputs past the checkpoint truncated and
# rewritten), after kill -9 in the middle of writing a checkpoint (test hook
# DRYFRAC_CKPT_DELAY_MS holds the temporary file before the rename), after kill -9
# between the last outputs and the checkpoint that marks the run finished, after a
# chain of interruptions, with another thread count on resume, and in --until
# chunks; a directory a run is writing cannot be resumed or --force'd. A finished run
# resumes to "already finished", exit 0, nothing changed. The same with the
# current-Hessian multigrid (elastic.precond = current). Small lattice (8^3).
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
T=$(mktemp -d /tmp/dryfrac_t_resume.XXXXXX)
trap 'rm -rf "$T"' EXIT
P="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s water.E_p=0.03 -s time.t_end_h=30 -s time.dt_h=0.5
   -s run.checkpoint_every_h=4 -s run.threads=1 -s run.vtk_times=10,26,30"
fail=0
die() { echo "FAIL: $*"; fail=1; }

# compare two run dirs: every file bit for bit; run_stats.tsv without its wall-clock rows
same_run() {
    a=$1; b=$2; what=$3
    for f in "$a"/*; do
        n=$(basename "$f")
        [ -e "$b/$n" ] || { die "$what: $n missing"; continue; }
        case "$n" in
        run_stats.tsv)
            grep -v '^wall' "$f" > "$T/x.a"; grep -v '^wall' "$b/$n" > "$T/x.b"
            cmp -s "$T/x.a" "$T/x.b" || { die "$what: $n differs (non-timing rows)"; diff "$T/x.a" "$T/x.b" | head -5; } ;;
        checkpoint.h5)
            if [ "${CKPT_DATA_ONLY:-0}" = 1 ]; then # params_ini records run.threads: compare the state
                for g in state water lattice cursors counters arrays; do h5dump -g /$g "$f" | tail -n +2; done > "$T/x.a"
                for g in state water lattice cursors counters arrays; do h5dump -g /$g "$b/$n" | tail -n +2; done > "$T/x.b"
                [ -s "$T/x.a" ] && cmp -s "$T/x.a" "$T/x.b" || die "$what: $n state differs (or h5dump gave nothing)"
            else cmp -s "$f" "$b/$n" || die "$what: $n differs"; fi ;;
        *) cmp -s "$f" "$b/$n" || die "$what: $n differs" ;;
        esac
    done
    for f in "$b"/*; do [ -e "$a/$(basename "$f")" ] || die "$what: extra file $(basename "$f")"; done
}

# wait (max 20 s) until depth_stats.tsv in dir has more than n lines (9 rows per
# simulated hour on 8^3: a clock in simulated time)
wait_lines() {
    i=0
    while [ "$(cat "$1/depth_stats.tsv" 2>/dev/null | wc -l)" -le "$2" ] && [ $i -lt 2000 ]; do sleep 0.01; i=$((i+1)); done
}

# a run stopped by SIGTERM after ~3 simulated hours: the first leg of a chunked resume
first_leg() {
    fd=$1; shift
    $DRYFRAC run "$@" -o "$fd" 2>"$fd.err" & pid=$!
    wait_lines "$fd" 30
    kill -TERM $pid; wait $pid
}
# one scalar dataset of dir's checkpoint
ckpt_value() { h5dump -d "$2" "$1/checkpoint.h5" | sed -n 's/.*(0): //p'; }

# reference: one uninterrupted run
$DRYFRAC run $P -o "$T/ref" 2>"$T/ref.err" || { cat "$T/ref.err"; echo "FAIL: reference run"; exit 1; }
nref=$(wc -l < "$T/ref/cracks.tsv")
echo "reference: $nref lines in cracks.tsv"
[ "$nref" -gt 50 ] || die "reference has too few breaks ($nref) to test anything"

# 1. SIGTERM at several points (by progress in cracks.tsv): exit 6, then resume
for at in 30 160 250; do
    d="$T/term$at"
    $DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$!
    wait_lines "$d" $at
    kill -TERM $pid; wait $pid; rc=$?
    if [ $rc -eq 6 ]; then
        grep -q "interrupted" "$d.err" || die "SIGTERM@$at: no 'interrupted' message"
        $DRYFRAC resume "$d" 2>>"$d.err" || die "SIGTERM@$at: resume failed: $(tail -1 "$d.err")"
    elif [ $rc -ne 0 ]; then die "SIGTERM@$at: exit $rc"; fi
    echo "SIGTERM after $at depth_stats lines: exit $rc"
    same_run "$T/ref" "$d" "SIGTERM@$at"
done

# 2. kill -9 at several moments between checkpoints (no clean-up at all)
for at in 100 180 235; do
    d="$T/kill$at"
    $DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$!
    wait_lines "$d" $at
    kill -9 $pid; wait $pid 2>/dev/null
    before=$(wc -l < "$d/depth_stats.tsv")
    if [ -e "$d/checkpoint.h5" ]; then
        $DRYFRAC resume "$d" 2>>"$d.err" || die "kill -9@$at: resume failed: $(tail -1 "$d.err")"
        echo "kill -9 after $at depth_stats lines ($before written): resumed"
        same_run "$T/ref" "$d" "kill-9@$at"
    else
        echo "kill -9 after $at lines: no checkpoint yet (skipped)"
    fi
done

# 2b. kill -9 at a random moment (the delay is printed so a failure can be reproduced),
#     then kill -9 the resume itself early (while it truncates/replays), then resume again
d="$T/random"
delay=$(awk 'BEGIN { srand(); printf "%.2f", 0.2 + 1.3 * rand() }')
$DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$!
sleep "$delay"; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
if [ -e "$d/checkpoint.h5" ]; then
    $DRYFRAC resume "$d" 2>>"$d.err" & pid=$!
    sleep 0.15; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
    $DRYFRAC resume "$d" 2>>"$d.err" || die "random kill ($delay s): resume failed: $(tail -1 "$d.err")"
    same_run "$T/ref" "$d" "kill -9 after $delay s, kill -9 of the resume, resume"
    echo "kill -9 after $delay s, kill -9 of the first resume after 0.15 s, resume: done"
else
    echo "kill -9 after $delay s: no checkpoint yet (skipped)"
fi

# 3. kill -9 mid-checkpoint: the temporary file exists, the previous checkpoint must be intact
d="$T/mid"
DRYFRAC_CKPT_DELAY_MS=400 $DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$!
i=0
while ! { [ -e "$d/checkpoint.h5" ] && [ -e "$d/checkpoint.h5.tmp" ]; } && [ $i -lt 600 ]; do sleep 0.02; i=$((i+1)); done
[ -e "$d/checkpoint.h5.tmp" ] || die "mid-checkpoint: never saw checkpoint.h5.tmp beside checkpoint.h5"
kill -9 $pid; wait $pid 2>/dev/null
[ -e "$d/checkpoint.h5.tmp" ] || die "mid-checkpoint: kill came too late"
$DRYFRAC resume "$d" 2>>"$d.err" || die "mid-checkpoint: resume failed: $(tail -1 "$d.err")"
rm -f "$d/checkpoint.h5.tmp" # the next checkpoint write replaces it; a leftover is harmless
same_run "$T/ref" "$d" "kill-9 mid-checkpoint"
echo "kill -9 mid-checkpoint: resumed from the previous checkpoint"

# 3b. kill -9 at t_end after the outputs are complete but before the checkpoint that
#     marks the run finished has landed (the hook holds it): that checkpoint is written
#     last, so resume must redo the last stretch rather than call the run finished
d="$T/finkill"
DRYFRAC_CKPT_DELAY_MS=600 $DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$!
i=0
while ! { [ -e "$d/run_stats.tsv" ] && [ -e "$d/checkpoint.h5.tmp" ]; } && [ $i -lt 6000 ]; do sleep 0.01; i=$((i+1)); done
# with the old order (finished checkpoint first) the two never coexist: this is the check
[ -e "$d/checkpoint.h5.tmp" ] && [ -e "$d/run_stats.tsv" ] || die "final checkpoint: never saw run_stats.tsv beside checkpoint.h5.tmp"
kill -9 $pid; wait $pid 2>/dev/null
if [ -e "$d/checkpoint.h5.tmp" ]; then
    $DRYFRAC resume "$d" > "$d.out" 2>>"$d.err" || die "final checkpoint: resume failed: $(tail -1 "$d.err")"
    grep -q "already finished" "$d.out" && die "final checkpoint: a run killed before its finished checkpoint was called finished"
    rm -f "$d/checkpoint.h5.tmp"
    same_run "$T/ref" "$d" "kill-9 before the finished checkpoint"
    echo "kill -9 between the last outputs and the finished checkpoint: resumed"
else
    echo "kill -9 between the last outputs and the finished checkpoint: the kill came after the 0.6 s hold (skipped)"
fi

# 4. a chain: SIGTERM, resume with 2 threads, SIGTERM again, resume
d="$T/chain"
$DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$!
wait_lines "$d" 60; kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 6 ] || die "chain: first leg exit $rc, expected 6 (interrupted)"
sed -i 's/^threads = 1/threads = 2/' "$d/params.ini"
$DRYFRAC resume "$d" 2>>"$d.err" & pid=$!
sleep 0.1; wait_lines "$d" 200; kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 0 ] || [ $rc -eq 6 ] || die "chain: second leg exit $rc"
$DRYFRAC resume "$d" 2>>"$d.err" || die "chain: final resume failed: $(tail -1 "$d.err")"
sed -i 's/^threads = 2/threads = 1/' "$d/params.ini"
CKPT_DATA_ONLY=1; same_run "$T/ref" "$d" "chain (1 -> 2 threads)"; CKPT_DATA_ONLY=0
echo "chain SIGTERM/resume(2 threads)/SIGTERM/resume: done"

# 5. resuming a finished run: exit 0, says so, changes nothing
cp -r "$T/ref" "$T/fin"
out=$($DRYFRAC resume "$T/fin" 2>&1); rc=$?
[ $rc -eq 0 ] || die "finished: exit $rc"
echo "$out" | grep -q "already finished" || die "finished: message '$out'"
same_run "$T/ref" "$T/fin" "resume of a finished run"

# 5b. --until: stop at a simulated time (exit 0, checkpoint at that time, run not
#     finished), continue in two more chunks; equals the uninterrupted run
d="$T/until"
first_leg "$d" $P
# the first leg ends wherever the SIGTERM caught it: the chunks are set from there
t0=$(ckpt_value "$d" /state/t_h)
# (a third and two thirds of the steps left, dt = 0.5 h: however far the SIGTERM let it run)
u1=$(awk -v t="$t0" 'BEGIN { k = int((30 - t) / 0.5 + 0.5); print t + 0.5 * int(k / 3) }')
u2=$(awk -v t="$t0" 'BEGIN { k = int((30 - t) / 0.5 + 0.5); print t + 0.5 * int(2 * k / 3) }')
awk -v t="$t0" -v u="$u1" 'BEGIN { exit !(u > t && 30 - t >= 1.5) }' ||
    die "--until: the first leg ran to t = $t0 h before the SIGTERM (too far)"
$DRYFRAC resume "$d" --until "$u1" > "$d.out1" 2>&1; rc=$?
[ $rc -eq 0 ] || die "--until $u1: exit $rc ($(cat "$d.out1"))"
[ -e "$d/run_stats.tsv" ] && die "--until $u1: run_stats.tsv written although the run is not finished"
# the leg's counters so far (for benchmarks of a stretch) say how far the run is
awk -F'\t' -v u="$u1" '$1 == "t_h" { ok = ($2 == u) } END { exit !ok }' "$d/run_stats_so_far.tsv" ||
    die "--until $u1: run_stats_so_far.tsv missing or not at t = $u1"
t=$(ckpt_value "$d" /state/t_h)
awk -v t="$t" -v u="$u1" 'BEGIN { exit !(t == u) }' || die "--until $u1: checkpoint at t = '$t'"
$DRYFRAC resume "$d" --until "$u2" > /dev/null 2>&1 || die "--until $u2 failed"
$DRYFRAC resume "$d" > /dev/null 2>&1 || die "final resume after --until failed"
same_run "$T/ref" "$d" "--until chunks"
[ -e "$d/run_stats_so_far.tsv" ] && die "--until: run_stats_so_far.tsv left behind by the finished run"
$DRYFRAC resume "$d" --until x > /dev/null 2>&1; [ $? -eq 2 ] || die "--until x: not exit 2"

# 5c. one writer per run directory: while a run is going, resume and run --force on its
#     directory are refused (exit 2, "in use"), and the run's files come out intact
d="$T/busy"
DRYFRAC_CKPT_DELAY_MS=1500 $DRYFRAC run $P -o "$d" 2>"$d.err" & pid=$! # slow checkpoints keep it running
wait_lines "$d" 160
kill -0 $pid 2>/dev/null || die "busy: the run ended before the test could reach it"
out=$($DRYFRAC resume "$d" 2>&1); rc=$?
[ $rc -eq 2 ] || die "resume of a running run: exit $rc (expected 2)"
echo "$out" | grep -q "in use" || die "resume of a running run: message '$out'"
out=$($DRYFRAC run $P -o "$d" --force 2>&1); rc=$?
[ $rc -eq 2 ] || die "run --force on a running run: exit $rc (expected 2)"
echo "$out" | grep -q "in use" || die "run --force on a running run: message '$out'"
wait $pid || die "the running run failed after the refused attempts"
same_run "$T/ref" "$d" "run next to refused resume/run --force"
echo "busy directory: resume and run --force refused while a run writes it"

# 7. elastic.precond = current: the multigrid is rebuilt on the Hessian at a step
#    start every 3 steps here once cracking has begun (the switch step, the last
#    rebuild's step and geometry are checkpointed; between rebuilds it follows the
#    breaks); SIGTERM at two points and a 2-thread leg resume bit for bit; the
#    breaks are those of the default (reference-K0) run, the preconditioner does not
#    change the physics here
PC="$P -s elastic.precond=current -s elastic.precond_rebuild_steps=3"
$DRYFRAC run $PC -o "$T/pcref" 2>"$T/pcref.err" || die "precond=current: run failed: $(tail -1 "$T/pcref.err")"
sw=$(awk '$1 == "precond_switch_step" { print $2 }' "$T/pcref/run_stats.tsv")
[ -n "$sw" ] && [ "$sw" -ge 0 ] || die "precond=current: no switch recorded (precond_switch_step '$sw')"
nreb=$(awk '$1 == "precond_rebuilds" { print $2 }' "$T/pcref/run_stats.tsv")
steps=$(awk '$1 == "steps" { print $2 }' "$T/pcref/run_stats.tsv")
[ -n "$nreb" ] && [ "$nreb" -gt 2 ] && [ $((3 * nreb)) -le $((steps - sw + 3)) ] ||
    die "precond=current: $nreb rebuilds from step $sw to $steps, not one per 3 steps"
# same springs at the same steps in the same order (force_over_Fc may differ in its last digits)
cut -f1-8 "$T/ref/cracks.tsv" > "$T/x.a"; cut -f1-8 "$T/pcref/cracks.tsv" > "$T/x.b"
cmp -s "$T/x.a" "$T/x.b" || die "precond=current: other breaks than the reference-K0 run ($(wc -l < "$T/x.b") vs $nref lines)"
for at in 120 230; do
    d="$T/pc$at"
    $DRYFRAC run $PC -o "$d" 2>"$d.err" & pid=$!
    wait_lines "$d" $at
    kill -TERM $pid 2>/dev/null; wait $pid; rc=$?
    if [ $rc -eq 6 ]; then
        sed -i 's/^threads = 1/threads = 2/' "$d/params.ini"
        $DRYFRAC resume "$d" 2>>"$d.err" || die "precond=current SIGTERM@$at: resume failed: $(tail -1 "$d.err")"
        sed -i 's/^threads = 2/threads = 1/' "$d/params.ini"
    elif [ $rc -ne 0 ]; then die "precond=current SIGTERM@$at: exit $rc"; fi
    CKPT_DATA_ONLY=1; same_run "$T/pcref" "$d" "precond=current SIGTERM@$at, resumed with 2 threads"; CKPT_DATA_ONLY=0
done
# and legs ending between rebuilds (--until: deterministic), the second with 2 threads:
# each resume restores the multigrid from the checkpointed geometry of its last rebuild
d="$T/pcuntil"
first_leg "$d" $PC
t0=$(ckpt_value "$d" /state/t_h)
ts=$(awk -v s="$sw" 'BEGIN { print 0.5 * s }')
awk -v t="$t0" -v s="$ts" 'BEGIN { exit !(t < s) }' || die "precond=current --until: the first leg ran to t = $t0 h, past the switch"
u1=$(awk -v s="$sw" 'BEGIN { print 0.5 * (s + 4) }'); u2=$(awk -v s="$sw" 'BEGIN { print 0.5 * (s + 8) }')
$DRYFRAC resume "$d" --until "$u1" > /dev/null 2>&1 || die "precond=current --until $u1 failed"
rs=$(ckpt_value "$d" /counters/precond_reb_step)
[ -n "$rs" ] && [ "$rs" -ge 0 ] && [ "$rs" -lt $((sw + 8)) ] || die "precond=current --until $u1: last rebuild at step '$rs'"
h5dump -d /arrays/precond_positions "$d/checkpoint.h5" > /dev/null 2>&1 || die "precond=current --until $u1: no multigrid geometry in the checkpoint"
sed -i 's/^threads = 1/threads = 2/' "$d/params.ini"
$DRYFRAC resume "$d" --until "$u2" > /dev/null 2>&1 || die "precond=current --until $u2 failed"
sed -i 's/^threads = 2/threads = 1/' "$d/params.ini"
$DRYFRAC resume "$d" > /dev/null 2>&1 || die "precond=current: final resume failed"
CKPT_DATA_ONLY=1; same_run "$T/pcref" "$d" "precond=current, --until legs ending between rebuilds"; CKPT_DATA_ONLY=0
echo "precond=current: switched at step $sw, $nreb rebuilds; --until legs to $u1 and $u2 h: identical"
echo "precond=current: switched at step $sw, $nreb rebuilds; SIGTERM + resume (2 threads) at two points: identical"

# 6. the checkpoint is readable from h5py (where python3-h5py is installed)
if /usr/bin/python3 -c 'import h5py' 2>/dev/null; then
    /usr/bin/python3 - "$T/ref/checkpoint.h5" <<'EOF' || die "h5py could not read the checkpoint"
import sys, h5py
f = h5py.File(sys.argv[1], "r")
assert f.attrs["format"] == b"dryfrac-checkpoint", f.attrs["format"]
assert int(f.attrs["format_version"]) == 1
assert f["lattice/positions"].shape == (9 * 9 * 9, 3)
assert f["lattice/broken"].shape == (9 * 9 * 9 * 9,)
assert f["water/theta_L"].shape == (9,)
assert int(f["state/finished"][()]) == 1 and abs(f["state/t_h"][()] - 30.0) < 1e-12
assert b"N_x = 8" in f["params_ini"][()]
n = int(f["lattice/broken"][()].sum())
print("h5py: ok,", n, "broken springs, cracks.tsv cursor", int(f["cursors/cracks.tsv"][()]))
EOF
else
    echo "h5py not installed: h5py check skipped"
fi

[ $fail -eq 0 ] && echo "t_resume: ok"
exit $fail
