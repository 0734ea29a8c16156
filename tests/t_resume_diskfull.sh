#!/bin/sh
# t_resume_diskfull.sh — a full disk costs no more than the time since the last
# checkpoint: on a 96 KiB tmpfs the run fails with a clear "No space left" error
# (exit 3) when a checkpoint no longer fits, the previous checkpoint is intact and no
# temporary file is left; the directory copied to a roomy disk resumes to outputs
# identical to an uninterrupted run's. Needs root to mount a tmpfs; skipped otherwise.
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
T=$(mktemp -d /tmp/dryfrac_t_diskfull.XXXXXX)
mkdir -p "$T/tiny"
if ! mount -t tmpfs -o size=96k tmpfs "$T/tiny" 2>/dev/null; then
    rm -rf "$T"
    echo "t_resume_diskfull: cannot mount a tmpfs here (not root?): skipped"
    exit 0
fi
trap 'umount "$T/tiny" 2>/dev/null; rm -rf "$T"' EXIT
P="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s water.E_p=0.03 -s time.t_end_h=30 -s time.dt_h=0.5
   -s run.threads=1 -s run.checkpoint_every_h=4 -s run.vtk_times="
fail=0
die() { echo "FAIL: $*"; fail=1; }

$DRYFRAC run $P -o "$T/tiny/r" 2>"$T/full.err"; rc=$?
echo "run on a 96 KiB disk: exit $rc: $(cat "$T/full.err")"
[ $rc -eq 3 ] || die "expected exit 3 (I/O error), got $rc"
grep -q -E "No space left|disk full" "$T/full.err" || die "message does not say the disk is full"
[ ! -e "$T/tiny/r/checkpoint.h5.tmp" ] || die "temporary checkpoint left behind"
[ -e "$T/tiny/r/checkpoint.h5" ] || die "no previous checkpoint"
cp -r "$T/tiny/r" "$T/moved"
$DRYFRAC resume "$T/moved" 2>"$T/resume.err" || die "resume after moving: $(cat "$T/resume.err")"
$DRYFRAC run $P -o "$T/ref" 2>/dev/null || die "reference run failed"
for f in "$T/ref"/*; do
    n=$(basename "$f")
    case "$n" in
    run_stats.tsv) grep -v '^wall' "$f" > "$T/a"; grep -v '^wall' "$T/moved/$n" > "$T/b" ;;
    *) cp "$f" "$T/a"; cp "$T/moved/$n" "$T/b" 2>/dev/null || : > "$T/b" ;;
    esac
    cmp -s "$T/a" "$T/b" || die "$n differs from the uninterrupted run's"
done
[ $fail -eq 0 ] && echo "t_resume_diskfull: ok"
exit $fail
