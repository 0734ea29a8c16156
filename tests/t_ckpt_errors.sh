#!/bin/sh
# t_ckpt_errors.sh — `dryfrac resume` refuses a corrupt, truncated, foreign or
# other-version checkpoint, a params.ini that differs from the checkpoint's, and a
# run dir whose outputs are shorter than the checkpoint recorded: exit 2, one line
# "dryfrac: error: ...", and not one byte of the directory changed. Control: the
# untouched copy resumes (exit 0).
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
T=$(mktemp -d /tmp/dryfrac_t_ckpt_errors.XXXXXX)
trap 'rm -rf "$T"' EXIT
P="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s water.E_p=0.03 -s time.t_end_h=30 -s time.dt_h=0.5
   -s run.checkpoint_every_h=4 -s run.threads=1"
fail=0
die() { echo "FAIL: $*"; fail=1; }
PY=/usr/bin/python3
have_h5py=0
$PY -c 'import h5py' 2>/dev/null && have_h5py=1

# an interrupted run: checkpoint of an unfinished run
# (DRYFRAC_SLOW_AFTER_H: the run slows down after 2 h, so it cannot finish before the signal under load)
DRYFRAC_SLOW_AFTER_H=2 $DRYFRAC run $P -o "$T/base" 2>"$T/base.err" & pid=$!
i=0
while [ "$(cat "$T/base/depth_stats.tsv" 2>/dev/null | wc -l)" -le 150 ] && [ $i -lt 2000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 6 ] || { echo "FAIL: could not interrupt the base run (exit $rc)"; exit 1; }

snap() { (cd "$1" && find . -type f | sort | xargs md5sum); }

# expect_refusal NAME PATTERN: resume of $T/NAME exits 2, prints one error line matching PATTERN, changes nothing
expect_refusal() {
    d="$T/$1"
    snap "$d" > "$T/$1.before"
    $DRYFRAC resume "$d" > "$T/$1.out" 2> "$T/$1.err"; rc=$?
    [ $rc -eq 2 ] || die "$1: exit $rc, expected 2 ($(cat "$T/$1.err"))"
    [ "$(wc -l < "$T/$1.err")" -eq 1 ] || die "$1: expected one stderr line, got: $(cat "$T/$1.err")"
    grep -q "^dryfrac: error: .*$2" "$T/$1.err" || die "$1: message '$(cat "$T/$1.err")' lacks '$2'"
    snap "$d" > "$T/$1.after"
    cmp -s "$T/$1.before" "$T/$1.after" || die "$1: the directory was modified"
    echo "$1: exit $rc: $(cat "$T/$1.err")"
}

mk() { rm -rf "$T/$1"; cp -r "$T/base" "$T/$1"; }
CK=checkpoint.h5
size=$(stat -c %s "$T/base/$CK")

mk flipped; printf '\377\377\377\377\377\377\377\377' | dd of="$T/flipped/$CK" bs=1 seek=$((size * 3 / 4)) conv=notrunc 2>/dev/null
expect_refusal flipped "corrupt"
mk half; truncate -s $((size / 2)) "$T/half/$CK"; expect_refusal half "checkpoint"
mk empty; : > "$T/empty/$CK"; expect_refusal empty "not an HDF5 file"
mk text; cp "$T/base/params.ini" "$T/text/$CK"; expect_refusal text "not an HDF5 file"
# a file on which the HDF5 library itself crashes (SEGV in H5F__accum_read; found by
# tests/fuzz/fuzz_ckpt.c): a child process reads it first, so this is bad input too
# (the 2x2x2 run directory the fuzz targets use, with that file as its checkpoint)
mkdir "$T/hdf5crash" && cp "$(dirname "$0")"/fuzz/data/run2/*.tsv "$(dirname "$0")/fuzz/data/run2/params.ini" "$T/hdf5crash/" &&
    cp "$(dirname "$0")/fuzz/regress/hdf5_segv_accum_read.h5" "$T/hdf5crash/$CK"
# (an ASan build, make sanitize: ASan ends the child with exit status 1 instead of the
# signal, and its allocator maps inside the space it reserved at the start, so the
# address-space bound does not stop a runaway: those files are left out there)
asan=0
ldd "$DRYFRAC" 2>/dev/null | grep -q libasan && asan=1
if [ $asan -eq 1 ]; then sig="exit status 1"; else sig="signal 11"; fi
expect_refusal hdf5crash "is corrupt: the HDF5 library failed reading it ($sig)"
# a heap overflow inside H5Aexists (attribute messages of a corrupt object header)
cp "$(dirname "$0")/fuzz/regress/hdf5_heap_overflow_attr_exists.h5" "$T/hdf5crash/$CK"
expect_refusal hdf5crash "is corrupt: the HDF5 library failed reading it ($sig"
# a file on which HDF5 allocates without end (gigabytes a minute, then the OOM killer;
# fuzz_ckpt): the child reading it has an address-space bound, so it is refused in
# seconds with a few hundred MB (the old guard: the 60 s alarm, 5 GB by then)
cp "$(dirname "$0")/fuzz/regress/hdf5_runaway_60s.h5" "$T/hdf5crash/$CK"
t0=$(date +%s)
[ $asan -eq 1 ] ||
    expect_refusal hdf5crash "is corrupt: the HDF5 library used more than .* MB of memory reading this .*-byte file"
[ $(( $(date +%s) - t0 )) -lt 30 ] || die "hdf5 runaway: refused only after $(( $(date +%s) - t0 )) s"
# every file of tests/fuzz/regress/ (one per kind of HDF5 fault fuzz_ckpt found: SEGVs and
# heap overflows decoding attribute messages under H5Aexists, mallocs of GBs in H5C_protect
# at H5Fopen and H5Gopen, a runaway; bench/RESULTS.md "Fuzzing"): bad input, in seconds
for r in "$(dirname "$0")"/fuzz/regress/*.h5; do
    [ $asan -eq 1 ] && case $r in *runaway*) continue ;; esac
    cp "$r" "$T/hdf5crash/$CK"
    t0=$(date +%s)
    expect_refusal hdf5crash "checkpoint"
    [ $(( $(date +%s) - t0 )) -lt 30 ] || die "$(basename "$r"): refused only after $(( $(date +%s) - t0 )) s"
done
mk nockpt; rm "$T/nockpt/$CK"; expect_refusal nockpt "has no checkpoint"
mk noparams; rm "$T/noparams/params.ini"; expect_refusal noparams "not a dryfrac run directory"
mk seed; sed -i 's/^seed = 1$/seed = 2/' "$T/seed/params.ini"; expect_refusal seed "run.seed differs"
mk dg; sed -i 's/^d_g = .*/d_g = 0.1/' "$T/dg/params.ini"; expect_refusal dg "water.d_g differs"
mk shortout; truncate -s 10 "$T/shortout/cracks.tsv"; expect_refusal shortout "fewer than"
mk noout; rm "$T/noout/depth_stats.tsv"; expect_refusal noout "depth_stats.tsv is missing"
rm -rf "$T/missing"; mkdir -p "$T/missing"; expect_refusal missing "not a dryfrac run directory"

if [ $have_h5py -eq 1 ]; then
    mk foreign; $PY -c "import h5py,sys; f=h5py.File(sys.argv[1],'w'); f['x']=[1.0,2.0]; f.close()" "$T/foreign/$CK"
    expect_refusal foreign "not a dryfrac checkpoint"
    mk progver; $PY -c "
import h5py,sys,numpy as np
f=h5py.File(sys.argv[1],'r+'); f.attrs['program_version']=np.bytes_(b'9.9.9'); f.close()" "$T/progver/$CK"
    expect_refusal progver "written by dryfrac 9.9.9"
    mk fmtver; $PY -c "
import h5py,sys,numpy as np
f=h5py.File(sys.argv[1],'r+'); f.attrs['format_version']=np.int64(2); f.close()" "$T/fmtver/$CK"
    expect_refusal fmtver "format version 2"
    mk edited; $PY -c "
import h5py,sys
f=h5py.File(sys.argv[1],'r+'); p=f['lattice/positions']; a=p[()]; a[5,1]+=1e-9; p[...]=a; f.close()" "$T/edited/$CK"
    expect_refusal edited "checksum"
else
    echo "h5py not installed: foreign-HDF5 / version / edited-data cases skipped"
fi

# control: the untouched copy resumes and finishes
mk good
$DRYFRAC resume "$T/good" 2>"$T/good.err" || die "control: intact checkpoint did not resume: $(cat "$T/good.err")"
tail -1 "$T/good/depth_stats.tsv" | grep -q '^30	' || die "control: resumed run did not reach t_end"

[ $fail -eq 0 ] && echo "t_ckpt_errors: ok"
exit $fail
