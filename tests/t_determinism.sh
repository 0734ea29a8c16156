#!/bin/sh
# t_determinism.sh — the same parameters and seed give identical output files,
# bit for bit, with 1 and 2 threads (run.threads and OMP_NUM_THREADS) and across
# repeated runs, on a 10^3 lattice with a few hundred breaks. Files that must
# differ (params.ini records run.threads; run_stats.tsv has wall-clock rows) are
# compared without those lines; the checkpoint's state arrays via h5dump.
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
# the machine is shared (CI, other jobs): sleeping rather than spinning OpenMP
# workers keeps 2-thread runs fast there; it cannot change any result
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
T=$(mktemp -d /tmp/dryfrac_t_determinism.XXXXXX)
trap 'rm -rf "$T"' EXIT
P="-s lattice.N_x=10 -s lattice.N_y=10 -s lattice.N_z=10 -s water.E_p=0.03 -s time.t_end_h=30 -s time.dt_h=0.5
   -s run.vtk_times=25,30"
fail=0
die() { echo "FAIL: $*"; fail=1; }

run() { # name, extra args; env passes through
    d="$T/$1"; shift
    $DRYFRAC run $P "$@" -o "$d" 2>"$d.err" || { die "run $d failed: $(tail -1 "$d.err")"; return 1; }
}

# same_out A B: every output file equal; params.ini without 'threads', run_stats.tsv
# without wall rows, checkpoint.h5 by its data (h5dump of state, water, lattice, cursors, counters)
same_out() {
    for f in "$T/$1"/*; do
        n=$(basename "$f"); g="$T/$2/$n"
        [ -e "$g" ] || { die "$1 vs $2: $n missing"; continue; }
        case "$n" in
        params.ini) grep -v '^threads' "$f" > "$T/a"; grep -v '^threads' "$g" > "$T/b" ;;
        run_stats.tsv) grep -v '^wall' "$f" > "$T/a"; grep -v '^wall' "$g" > "$T/b" ;;
        checkpoint.h5)
            if command -v h5dump >/dev/null; then
                for grp in state water lattice cursors counters arrays; do
                    h5dump -g /$grp "$f" | tail -n +2; done > "$T/a"
                for grp in state water lattice cursors counters arrays; do
                    h5dump -g /$grp "$g" | tail -n +2; done > "$T/b"
            else die "h5dump not installed (setup.sh installs hdf5-tools): checkpoints not compared"; : > "$T/a"; : > "$T/b"; fi ;;
        *) cp "$f" "$T/a"; cp "$g" "$T/b" ;;
        esac
        cmp -s "$T/a" "$T/b" || { die "$1 vs $2: $n differs"; diff "$T/a" "$T/b" | head -4; }
    done
}

run t1 -s run.threads=1
run t2 -s run.threads=2
OMP_NUM_THREADS=2 run omp2 -s run.threads=0
run t1again -s run.threads=1
n=$(($(wc -l < "$T/t1/cracks.tsv") - 1))
echo "10^3 lattice, 30 h: $n breaks in cracks.tsv"
[ "$n" -gt 100 ] || die "too few breaks ($n) for a meaningful comparison"
same_out t1 t2
same_out t1 omp2
same_out t1 t1again
# and the checkpoints of a repeated run are identical files
cmp -s "$T/t1/checkpoint.h5" "$T/t1again/checkpoint.h5" || die "checkpoint.h5 of a repeated run differs"

[ $fail -eq 0 ] && echo "t_determinism: ok (1 thread = 2 threads = OMP_NUM_THREADS=2 = repeat)"
exit $fail
