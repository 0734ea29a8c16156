#!/bin/sh
# t_resume_cascade.sh — checkpoints inside a cascade (issue 15; since 2026-12-21 the
# cascade itself is checkpointed): SIGINT/SIGTERM inside a cascade writes a checkpoint
# after the break it caught (exit 6), and run.checkpoint_wall_s applies inside cascades
# too. A resume continues the cascade: every output, the final checkpoint.h5 included,
# is the uninterrupted run's bit for bit, in fast (free and periodic), certified and
# exact mode, with another thread count on the resume, across a --until leg that ends at
# the checkpoint itself, and after kill -9 of a run that
# checkpoints after every break. The stop is raised at the n-th cascade break by the
# test hook DRYFRAC_STOP_AT_BREAK, in the middle of each run's largest cascade.
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
T=$(mktemp -d /tmp/dryfrac_t_resume_cascade.XXXXXX)
trap 'rm -rf "$T"' EXIT
export OMP_WAIT_POLICY=passive
fail=0
die() { echo "FAIL: $*"; fail=1; }
B="-s run.threads=1 -s run.progress=off -s run.vtk_times=1000"
P="$B -s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s time.t_end_h=100"
FILES="cracks.tsv depth_stats.tsv front.tsv water_mass.tsv water_profiles.tsv checkpoint.h5"
same() { # $1 reference dir, $2 dir, $3 what: the outputs, bit for bit
    for f in $FILES; do
        cmp -s "$1/$f" "$2/$f" || die "$3: $f differs from the uninterrupted run's"
    done
}
# a checkpoint's state without params_ini (which records run.threads)
ckpt_state() { for g in state water lattice cursors counters arrays; do h5dump -g /$g "$1/checkpoint.h5" | tail -n +2; done; }
# the largest cascade's step S and time, and the break number of its 10th break
largest() {
    awk -F'\t' 'NR > 1 && $1 > 0 {c[$2]++; t[$2] = $1} END {m = 0; for (k in c) if (c[k] > m) {m = c[k]; s = k}
        print s, t[s], m}' "$1/cracks.tsv"
}
nth() { awk -F'\t' -v S="$2" 'NR > 1 && $1 > 0 && $2 < S {c++} END {print c + 10}' "$1/cracks.tsv"; }

# one mode: label, then its -s options (after $B)
mode_case() {
    lab=$1; shift
    $DRYFRAC run $B "$@" -o "$T/ref_$lab" > /dev/null 2>&1 || { die "$lab: reference run"; return; }
    read S tS m <<EOF2
$(largest "$T/ref_$lab")
EOF2
    [ "${m:-0}" -ge 15 ] || { die "$lab: largest cascade has ${m:-0} breaks, too few to stop inside"; return; }
    n=$(nth "$T/ref_$lab" "$S")
    # 1. SIGTERM-like stop at break n, checkpoints every 10 h: a checkpoint inside the cascade
    d="$T/a_$lab"
    DRYFRAC_STOP_AT_BREAK=$n $DRYFRAC run $B "$@" -s run.checkpoint_every_h=10 -o "$d" > /dev/null 2> "$d.err"; rc=$?
    [ $rc -eq 6 ] || die "$lab: stop inside the cascade: exit $rc, want 6 ($(cat "$d.err"))"
    grep -q "interrupted inside the cascade of the step to t = $tS h after 10 of its breaks; checkpoint written" "$d.err" ||
        die "$lab: message: $(cat "$d.err")"
    cs=$(h5dump -d /counters/cascade_step "$d/checkpoint.h5" 2>/dev/null | sed -n 's/.*(0): //p')
    [ "$cs" = "$S" ] || die "$lab: the checkpoint's cascade_step is '$cs', want $S"
    # resume with 2 threads (the outputs do not depend on the thread count)
    sed -i 's/^threads = 1/threads = 2/' "$d/params.ini"
    $DRYFRAC resume "$d" > /dev/null 2> "$d.err2" || die "$lab: resume from inside the cascade failed: $(tail -1 "$d.err2")"
    sed -i 's/^threads = 2/threads = 1/' "$d/params.ini"
    for f in $FILES; do
        [ "$f" = checkpoint.h5 ] && continue # it records run.threads in params_ini: its state below
        cmp -s "$T/ref_$lab/$f" "$d/$f" || die "$lab: $f differs after the resume from inside the cascade"
    done
    ckpt_state "$T/ref_$lab" > "$T/x.a"; ckpt_state "$d" > "$T/x.b"
    [ -s "$T/x.a" ] && cmp -s "$T/x.a" "$T/x.b" || die "$lab: the final checkpoint's state (positions to the last bit) differs"
    echo "$lab: stop at break $n (10th of step $S, $m breaks): checkpoint inside the cascade, resumed with 2 threads: identical"
}
# 16 x 16 x 10: windows smaller than the lattice, so that the cascade state matters
L16="-s lattice.N_x=16 -s lattice.N_y=16 -s lattice.N_z=10 -s time.t_end_h=100"
L8="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s time.t_end_h=100"
mode_case fast $L16
mode_case certified $L16 -s elastic.relax=certified
mode_case exact $L8 -s elastic.relax=exact
mode_case periodic -s lattice.N_x=16 -s lattice.N_y=16 -s lattice.N_z=8 -s time.t_end_h=90 -s lattice.boundary_xy=periodic

# 2. no checkpoint yet (every_h = 0, wall 1e6 s): the stop inside the cascade checkpoints there
read S tS m <<EOF2
$(largest "$T/ref_fast")
EOF2
n=$(nth "$T/ref_fast" "$S")
d="$T/b"
DRYFRAC_STOP_AT_BREAK=$n $DRYFRAC run $B $L16 -s run.checkpoint_every_h=0 -s run.checkpoint_wall_s=1e6 -o "$d" > /dev/null 2> "$d.err"; rc=$?
[ $rc -eq 6 ] && grep -q "inside the cascade of the step to t = $tS h after 10 of its breaks; checkpoint written" "$d.err" ||
    die "no checkpoint yet: exit $rc, $(cat "$d.err")"
# a --until leg to the checkpoint's own time continues nothing and keeps the cascade state
t0=$(h5dump -d /state/t_h "$d/checkpoint.h5" | sed -n 's/.*(0): //p')
$DRYFRAC resume "$d" --until "$t0" > /dev/null 2>&1 || die "resume --until $t0 from inside the cascade failed"
cs=$(h5dump -d /counters/cascade_step "$d/checkpoint.h5" 2>/dev/null | sed -n 's/.*(0): //p')
[ "$cs" = "$S" ] || die "resume --until $t0: the checkpoint's cascade_step is '$cs', want $S"
$DRYFRAC resume "$d" > /dev/null 2>&1 || die "resume after the stop (no earlier checkpoint) failed"
for f in cracks.tsv depth_stats.tsv front.tsv water_mass.tsv water_profiles.tsv; do
    cmp -s "$T/ref_fast/$f" "$d/$f" || die "b: $f differs from the uninterrupted run's"
done
echo "stop before any other checkpoint, --until its time, resume: identical"

# 3. a checkpoint after every break and every step (wall 1e-9 s) changes nothing; kill -9
#    at a random moment of such a run, resume: identical, final checkpoint included (8^3)
$DRYFRAC run $P -o "$T/ref8" > /dev/null 2>&1 || die "8^3 reference run"
d="$T/c"
$DRYFRAC run $P -s run.checkpoint_wall_s=1e-9 -o "$d" > /dev/null 2>&1 || die "checkpoint after every break: run failed"
sed -i 's/^checkpoint_wall_s = .*/checkpoint_wall_s = 300/' "$d/params.ini" 2>/dev/null
for f in cracks.tsv depth_stats.tsv front.tsv water_mass.tsv water_profiles.tsv; do
    cmp -s "$T/ref8/$f" "$d/$f" || die "checkpoint after every break: $f differs from the run without"
done
delay=$(awk 'BEGIN { srand(); printf "%.2f", 0.3 + 1.2 * rand() }')
d="$T/k"
$DRYFRAC run $P -s run.checkpoint_wall_s=1e-9 -o "$d" > /dev/null 2>&1 & pid=$!
sleep "$delay"; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
if [ -e "$d/checkpoint.h5" ]; then
    incasc=$(h5dump -d /counters/cascade_step "$d/checkpoint.h5" 2>/dev/null | sed -n 's/.*(0): //p')
    $DRYFRAC resume "$d" > /dev/null 2> "$d.err" || die "kill -9 after $delay s: resume failed: $(tail -1 "$d.err")"
    [ -e "$T/c/checkpoint.h5" ] && same "$T/c" "$d" "kill -9 after $delay s (checkpoint ${incasc:+inside the cascade of step $incasc}), resume"
    echo "kill -9 after $delay s of a run checkpointing after every break${incasc:+ (its checkpoint inside the cascade of step $incasc)}, resume: identical"
else
    echo "kill -9 after $delay s: no checkpoint yet (skipped)"
fi
[ $fail -eq 0 ] && echo "t_resume_cascade: ok"
exit $fail
