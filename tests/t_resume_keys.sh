#!/bin/sh
# t_resume_keys.sh — a resume takes the parameters of the run it continues, also for
# keys that did not exist when the run was written. A run's params.ini and the
# checkpoint's copy list every key of the build that wrote them; a key missing from
# both was unknown to that build, and it takes the value that reproduces what that
# build did (src/core/params.c, `absent`), not today's default. Checked on
# elastic.precond_rebuild_steps, whose absent value (1: a rebuild at every step start,
# the behaviour before the key) differs from its default (20): a run whose parameters
# lack the line resumes exactly as one that says 1, and not as one that says 20. A run
# whose parameters lack a key every writer knew is refused (exit 2, nothing written).
# The same rule for an ensemble's own params.ini. Small lattice (8^3).
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
SET=$(dirname "$DRYFRAC")/bench/bench_ckpt_set
T=$(mktemp -d /tmp/dryfrac_t_resume_keys.XXXXXX)
trap 'rm -rf "$T"' EXIT
fail=0
die() { echo "FAIL: $*"; fail=1; }
[ -x "$SET" ] || { echo "FAIL: $SET not built"; exit 1; }

# onset late (E_p Table I): the run is stopped long before the multigrid's switch
L="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s time.dt_h=0.5 -s run.threads=1 -s run.vtk_times=
   -s elastic.precond=current"
P="$L -s time.t_end_h=100"
stat_of() { awk -v k="$2" '$1 == k { print $2 }' "$1/run_stats.tsv"; }

$DRYFRAC run $P -o "$T/a" 2>"$T/a.err" & pid=$!
i=0
while [ "$(cat "$T/a/depth_stats.tsv" 2>/dev/null | wc -l)" -le 3 ] && [ $i -lt 2000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid 2>/dev/null; wait $pid; rc=$?
[ $rc -eq 6 ] || { echo "FAIL: the run was not interrupted (exit $rc): $(tail -1 "$T/a.err")"; exit 1; }
grep -q '^precond_rebuild_steps = 20$' "$T/a/params.ini" || die "params.ini lacks 'precond_rebuild_steps = 20'"

for v in keep one gone; do cp -r "$T/a" "$T/$v"; done
"$SET" "$T/one" 'precond_rebuild_steps = 20' 'precond_rebuild_steps = 1' || die "bench_ckpt_set (one) failed"
"$SET" "$T/gone" 'precond_rebuild_steps = 20' '' || die "bench_ckpt_set (gone) failed"
grep -q 'precond_rebuild_steps' "$T/gone/params.ini" && die "the key is still in gone/params.ini"
for v in keep one gone; do
    $DRYFRAC resume "$T/$v" > /dev/null 2>"$T/$v.err" || die "resume $v failed: $(tail -1 "$T/$v.err")"
done
sw=$(stat_of "$T/keep" precond_switch_step)
r20=$(stat_of "$T/keep" precond_rebuilds); r1=$(stat_of "$T/one" precond_rebuilds); rg=$(stat_of "$T/gone" precond_rebuilds)
echo "switch at step $sw; rebuilds: 20 -> $r20, 1 -> $r1, key absent -> $rg"
# the test can tell the two behaviours apart ...
[ -n "$r20" ] && [ -n "$r1" ] && [ "$r1" -gt $((r20 + 5)) ] || die "rebuilds with 1 ($r1) not well above those with 20 ($r20)"
# ... and the absent key behaves as 1, bit for bit
[ "$rg" = "$r1" ] || die "key absent: $rg rebuilds, the value 1 gives $r1"
cmp -s "$T/gone/cracks.tsv" "$T/one/cracks.tsv" || die "key absent: cracks.tsv differs from the run with 1"
cmp -s "$T/gone/depth_stats.tsv" "$T/one/depth_stats.tsv" || die "key absent: depth_stats.tsv differs from the run with 1"

# a key every checkpoint-writing build knew: refused, nothing written
cp -r "$T/a" "$T/nok1"
"$SET" "$T/nok1" 'k1 = 1' '' || die "bench_ckpt_set (k1) failed"
ls -l "$T/nok1" > "$T/nok1.before"
$DRYFRAC resume "$T/nok1" > /dev/null 2>"$T/nok1.err"; rc=$?
[ $rc -eq 2 ] || die "resume without elastic.k1: exit $rc, not 2"
grep -q 'elastic.k1' "$T/nok1.err" || die "the refusal does not name elastic.k1: $(cat "$T/nok1.err")"
[ "$(wc -l < "$T/nok1.err")" -eq 1 ] || die "the refusal is not one line: $(cat "$T/nok1.err")"
ls -l "$T/nok1" | cmp -s - "$T/nok1.before" || die "the refused resume changed the directory"

# an ensemble's own params.ini: a member not yet started takes the absent value too
$DRYFRAC ensemble $L -s time.t_end_h=2 --seeds 1 -o "$T/ens" > /dev/null 2>&1 || die "ensemble failed"
sed -i '/^precond_rebuild_steps = /d' "$T/ens/params.ini"
rm -rf "$T/ens/seed=1"
$DRYFRAC resume "$T/ens" > /dev/null 2>"$T/ens.err" || die "ensemble resume failed: $(tail -1 "$T/ens.err")"
grep -q '^precond_rebuild_steps = 1$' "$T/ens/seed=1/params.ini" ||
    die "the new member's params.ini has $(grep '^precond_rebuild_steps' "$T/ens/seed=1/params.ini"), not the absent value 1"
sed -i '/^k1 = /d' "$T/ens/params.ini"
$DRYFRAC resume "$T/ens" > /dev/null 2>"$T/ens2.err"; rc=$?
[ $rc -eq 2 ] && grep -q 'elastic.k1' "$T/ens2.err" || die "ensemble params.ini without elastic.k1: exit $rc, $(cat "$T/ens2.err")"

[ $fail -eq 0 ] && echo "t_resume_keys: OK"
exit $fail
