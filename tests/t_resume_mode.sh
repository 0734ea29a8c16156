#!/bin/sh
# t_resume_mode.sh — a run continues in its own elastic.relax mode (issue 13): the
# checkpoint records it (params_ini, counter relax_modes = 2); a params.ini edited to
# another mode is refused (exit 2, nothing touched); `resume --relax MODE` switches
# explicitly (exit 0, params.ini records the new mode, and the run then equals
# neither mode's uninterrupted run bit for bit, as documented); a bad --relax value
# and --relax on an ensemble are refused (exit 2). 8^3 lattice.
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
T=$(mktemp -d /tmp/dryfrac_t_resume_mode.XXXXXX)
trap 'rm -rf "$T"' EXIT
fail=0
die() { echo "FAIL: $*"; fail=1; }
P="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s water.E_p=0.03 -s time.t_end_h=120 -s time.dt_h=0.5
   -s run.threads=1 -s run.vtk_times= -s run.progress=off"
$DRYFRAC run $P -o "$T/a" > /dev/null 2>&1 &
pid=$!
# stop it with a checkpoint early on (SIGTERM once two hours are written: exit 6), then continue to 25 h
i=0
while [ "$(cat "$T/a/depth_stats.tsv" 2>/dev/null | wc -l)" -le 18 ] && [ $i -lt 2000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 6 ] || die "the first leg must end by SIGTERM with a checkpoint (exit $rc)"
$DRYFRAC resume "$T/a" --until 25 > /dev/null 2>&1 || die "resume --until 25"
h5dump -a /counters/relax_modes "$T/a/checkpoint.h5" > /dev/null 2>&1 ||
    h5dump -d /counters/relax_modes "$T/a/checkpoint.h5" > /dev/null 2>&1 ||
    h5dump "$T/a/checkpoint.h5" | grep -q relax_modes || die "checkpoint lacks the relax_modes counter"
grep -q '^relax = fast$' "$T/a/params.ini" || die "params.ini does not say relax = fast"
cp -r "$T/a" "$T/b"
# params.ini edited to another mode: refused, nothing touched
sed -i 's/^relax = fast$/relax = certified/' "$T/b/params.ini"
before=$(cat "$T/b/cracks.tsv" | md5sum)
$DRYFRAC resume "$T/b" > "$T/out" 2>&1; rc=$?
[ $rc -eq 2 ] || die "a params.ini in another mode must be refused (exit $rc)"
grep -q "differs from the checkpoint" "$T/out" || { cat "$T/out"; die "no message naming the difference"; }
[ "$(cat "$T/b/cracks.tsv" | md5sum)" = "$before" ] || die "a refused resume touched cracks.tsv"
# switched explicitly: works, and params.ini records it
sed -i 's/^relax = certified$/relax = fast/' "$T/b/params.ini"
$DRYFRAC resume "$T/b" --relax certified > "$T/out" 2>&1 || { cat "$T/out"; die "resume --relax certified"; }
grep -q '^relax = certified$' "$T/b/params.ini" || die "params.ini does not record the switched mode"
# the continued run in its own mode gives the uninterrupted run's files
$DRYFRAC run $P -o "$T/c" > /dev/null 2>&1 || die "uninterrupted run"
$DRYFRAC resume "$T/a" > /dev/null 2>&1 || die "resume in its own mode"
cmp -s "$T/a/cracks.tsv" "$T/c/cracks.tsv" || die "resume in the run's own mode differs from the uninterrupted run"
# bad values
$DRYFRAC resume "$T/a" --relax sloppy > "$T/out" 2>&1; rc=$?
[ $rc -eq 2 ] || die "--relax sloppy must be refused (exit $rc)"
grep -q "must be fast, exact or certified" "$T/out" || die "no message for a bad --relax"
$DRYFRAC ensemble -s lattice.N_x=6 -s lattice.N_y=6 -s lattice.N_z=6 -s time.t_end_h=2 -s run.progress=off \
    --seeds 1-2 -o "$T/e" > /dev/null 2>&1 || die "ensemble"
$DRYFRAC resume "$T/e" --relax exact > "$T/out" 2>&1; rc=$?
[ $rc -eq 2 ] || die "--relax on an ensemble must be refused (exit $rc)"
[ $fail -eq 0 ] && echo "t_resume_mode: ok"
exit $fail
