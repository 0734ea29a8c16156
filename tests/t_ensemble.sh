#!/bin/sh
# t_ensemble.sh — `dryfrac ensemble`: 2 sweep values x 2 seeds on 8^3 lattices,
# run serially, with --jobs 2 (forked members) and under mpirun -np 2 (rank 0 hands
# out members): all member files and the ensemble TSVs equal bit for bit (only the
# wall-clock rows of run_stats.tsv excepted). An interrupted ensemble is continued
# by re-running the same command (finished members kept) and by `dryfrac resume DIR`,
# with the same result; another specification on the same DIR is refused (exit 2).
# Finished members whose checkpoints were deleted are kept as they are (alone too:
# resume says "already finished").
# The averages are checked against an independent awk computation from cracks.tsv.
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
T=$(mktemp -d /tmp/dryfrac_t_ensemble.XXXXXX)
trap 'rm -rf "$T"' EXIT
P="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s water.E_p=0.03 -s time.t_end_h=30 -s time.dt_h=0.5
   -s run.threads=1 -s run.checkpoint_every_h=4 -s run.vtk_times=30"
E="--seeds 1-2 --sweep water.d_g=0.100,0.050"
fail=0
die() { echo "FAIL: $*"; fail=1; }

same_tree() { # A B what
    (cd "$1" && find . -type f | sort) > "$T/la"; (cd "$2" && find . -type f | sort) > "$T/lb"
    cmp -s "$T/la" "$T/lb" || { die "$3: file lists differ"; diff "$T/la" "$T/lb" | head -5; }
    for f in $(cat "$T/la"); do
        case "$f" in
        */run_stats.tsv) grep -v '^wall' "$1/$f" > "$T/a"; grep -v '^wall' "$2/$f" > "$T/b" ;;
        *) cp "$1/$f" "$T/a"; cp "$2/$f" "$T/b" ;;
        esac
        cmp -s "$T/a" "$T/b" || die "$3: $f differs"
    done
}

# serial
$DRYFRAC ensemble $P $E -o "$T/serial" > "$T/serial.out" 2>&1 || { cat "$T/serial.out"; die "serial ensemble failed"; }
cat "$T/serial.out"
[ "$(grep -c ': finished,' "$T/serial.out")" -eq 4 ] || die "serial: expected 4 member summary lines"
for f in ensemble_depth.tsv ensemble_mass.tsv ensemble_fit.tsv ensemble_members.tsv; do
    [ -s "$T/serial/$f" ] || die "serial: $f missing"
done

# the final-time average of one layer, recomputed from the members' cracks.tsv (layer = min(Z, Z+dZ))
for Z in 0 1 2; do
    want=$(cat "$T/serial/water.d_g=0.050/seed=1/cracks.tsv" "$T/serial/water.d_g=0.050/seed=2/cracks.tsv" |
        awk -v Z=$Z '$1 ~ /^[0-9.]+$/ { L = ($8 < 0) ? $5 + $8 : $5; if (L == Z) n++ } END { printf "%.10g", n / 2 }')
    got=$(awk -F'\t' -v Z=$Z '$1 == "0.050" && $2 == 30 && $3 == Z { print $6 }' "$T/serial/ensemble_depth.tsv")
    [ "$want" = "$got" ] || die "ensemble_depth: d_g=0.050 Z=$Z mean $got, recomputed $want"
done
echo "ensemble_depth.tsv agrees with an awk recount of cracks.tsv"

# ensemble_fit.tsv: range (the peak at Z >= 1 down to the deepest layer with >= 10 % of it)
# and least-squares exponent, recomputed from ensemble_depth.tsv
for v in 0.100 0.050; do
    want=$(awk -F'\t' -v v=$v '$1 == v && $2 == 30 { m[$3] = $6; z[$3] = $4; if ($3 > nl) nl = $3 }
        END { p = 1; for (L = 1; L <= nl; L++) if (m[L] > m[p]) p = L
              e = p; for (L = p; L <= nl; L++) if (m[L] >= 0.1 * m[p]) e = L
              for (L = p; L <= e; L++) if (m[L] > 0) { x = log(z[L]); y = log(m[L]); sx += x; sy += y; sxx += x*x; sxy += x*y; n++ }
              b = (n >= 3) ? (n*sxy - sx*sy) / (n*sxx - sx*sx) : "nan"
              printf "%.4g %.10g %.10g %d", b, z[p], z[e], n }' "$T/serial/ensemble_depth.tsv")
    got=$(awk -F'\t' -v v=$v '$1 == v { printf "%.4g %.10g %.10g %d", $3, $6, $7, $8 }' "$T/serial/ensemble_fit.tsv")
    [ -n "$got" ] && [ "$want" = "$got" ] || die "ensemble_fit: d_g=$v '$got', recomputed '$want'"
done
echo "ensemble_fit.tsv agrees with an awk fit of ensemble_depth.tsv ($got)"

# ensemble_cells.tsv: the members' cells, each counted by `dryfrac polygons` on its own
# (8^3, a0 = 0.3125 cm: z = 0.3 cm is layer 1), then averaged here
for f in ensemble_slope.tsv ensemble_alpha.tsv ensemble_cells.tsv; do
    [ -s "$T/serial/$f" ] || die "serial: $f missing"
done
for s in 1 2; do
    $DRYFRAC polygons "$T/serial/water.d_g=0.050/seed=$s" -o "$T/poly$s" > /dev/null 2>&1 || die "polygons seed $s"
done
want=$(cat "$T/poly1/polygons.tsv" "$T/poly2/polygons.tsv" | awk -F'\t' '$2 == 1 { n += $4; k++ } END { printf "%.6g", n / k }')
got=$(awk -F'\t' '$1 == "0.050" && $2 == 0.3 { print $5 }' "$T/serial/ensemble_cells.tsv")
[ -n "$got" ] && [ "$want" = "$got" ] || die "ensemble_cells: d_g=0.050 z=0.3 mean $got, polygons $want"
echo "ensemble_cells.tsv agrees with dryfrac polygons per member ($got cells at z = 0.3 cm)"

# --jobs 2
$DRYFRAC ensemble $P $E --jobs 2 -o "$T/jobs" > "$T/jobs.out" 2>&1 || { cat "$T/jobs.out"; die "--jobs 2 failed"; }
same_tree "$T/serial" "$T/jobs" "--jobs 2 vs serial"
# the members' progress (stderr not a terminal): one line per simulated 10 h, each naming its member
for m in water.d_g=0.100/seed=1 water.d_g=0.100/seed=2 water.d_g=0.050/seed=1 water.d_g=0.050/seed=2; do
    for t in 10.0 20.0 30.0; do
        grep -q "^dryfrac: $T/jobs/$m: t=$t/30 h breaks=[0-9]* wall .* ETA " "$T/jobs.out" ||
            die "--jobs 2: no progress line of $m at t = $t h: $(grep -c '^dryfrac: ' "$T/jobs.out") progress lines"
    done
done
[ "$(grep -c "^dryfrac: .*: t=" "$T/serial.out")" -eq 12 ] || die "serial: expected 12 member progress lines"
DRYFRAC_PROGRESS=0 $DRYFRAC ensemble $(echo "$P" | sed "s/t_end_h=30/t_end_h=10/; s/vtk_times=30/vtk_times=10/") $E -o "$T/silent" > "$T/silent.out" 2>&1 || die "DRYFRAC_PROGRESS=0 ensemble failed"
! grep -q "^dryfrac: .*: t=" "$T/silent.out" || die "DRYFRAC_PROGRESS=0: members still printed progress"

# MPI
if command -v mpirun >/dev/null; then
    # Under an ASan build, LeakSanitizer reports OpenMPI's own allocations (hwloc, MCA
    # components) at MPI_Finalize; our code's leaks are checked by the serial runs above.
    if ldd "$DRYFRAC" 2>/dev/null | grep -q libasan; then export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"; fi
    OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1 \
        timeout 300 mpirun --allow-run-as-root --oversubscribe --bind-to none -np 2 \
        $DRYFRAC ensemble $P $E -o "$T/mpi" > "$T/mpi.out" 2>&1 || { cat "$T/mpi.out"; die "mpirun -np 2 ensemble failed"; }
    cat "$T/mpi.out"
    grep -q "2 rank(s)" "$T/mpi.out" || die "mpirun: the ensemble did not see 2 ranks"
    grep -q "(rank 1)" "$T/mpi.out" || die "mpirun: rank 1 ran no member"
    same_tree "$T/serial" "$T/mpi" "mpirun -np 2 vs serial"
else
    die "mpirun not installed (setup.sh installs openmpi-bin)"
fi

# interrupted and continued: SIGTERM while member 2 runs, then the same command again
d="$T/again"
DRYFRAC_SLOW_AFTER_H=4 $DRYFRAC ensemble $P $E -o "$d" > "$T/again.out" 2>&1 & pid=$! # (slowed: the signal arrives before the end under load)
i=0; m2="$d/water.d_g=0.100/seed=2/depth_stats.tsv"
while [ "$(cat "$m2" 2>/dev/null | wc -l)" -le 120 ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 6 ] || die "interrupted ensemble: exit $rc, expected 6"
[ ! -e "$d/ensemble_depth.tsv" ] || die "interrupted ensemble wrote averages"
$DRYFRAC ensemble $P $E -o "$d" > "$T/again2.out" 2>&1 || { cat "$T/again2.out"; die "re-run of the ensemble failed"; }
grep -q "member 1/4.*kept" "$T/again2.out" || die "re-run: member 1 not kept: $(cat "$T/again2.out")"
grep -q "member 2/4.*resumed" "$T/again2.out" || die "re-run: member 2 not resumed: $(cat "$T/again2.out")"
same_tree "$T/serial" "$d" "interrupted + re-run vs serial"

# interrupted and continued with `dryfrac resume DIR`
d="$T/res"
DRYFRAC_SLOW_AFTER_H=4 $DRYFRAC ensemble $P $E -o "$d" > "$T/res.out" 2>&1 & pid=$!
i=0; m3="$d/water.d_g=0.050/seed=1/depth_stats.tsv"
while [ "$(cat "$m3" 2>/dev/null | wc -l)" -le 60 ] && [ $i -lt 4000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 6 ] || die "interrupted ensemble (resume DIR case): exit $rc, expected 6"
$DRYFRAC resume "$d" > "$T/res2.out" 2>&1 || { cat "$T/res2.out"; die "resume of the ensemble dir failed"; }
same_tree "$T/serial" "$d" "interrupted + resume DIR vs serial"

# --jobs 2 interrupted while the first two members (seed 1) run: the message counts only those that
# finished (the re-run keeps exactly those), not the interrupted ones; then it continues
d="$T/jobsint"
DRYFRAC_SLOW_AFTER_H=4 $DRYFRAC ensemble $P $E --jobs 2 -o "$d" > "$T/jobsint.out" 2>&1 & pid=$!
i=0; m3="$d/water.d_g=0.050/seed=1/depth_stats.tsv"
while [ "$(cat "$m3" 2>/dev/null | wc -l)" -le 60 ] && [ $i -lt 4000 ]; do sleep 0.01; i=$((i+1)); done
kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 6 ] || die "--jobs 2 interrupted: exit $rc, expected 6"
said=$(sed -n 's/.*ensemble interrupted (\([0-9]*\) of 4 members done.*/\1/p' "$T/jobsint.out")
$DRYFRAC resume "$d" > "$T/jobsint2.out" 2>&1 || { cat "$T/jobsint2.out"; die "resume of the --jobs 2 ensemble failed"; }
kept=$(grep -c "kept (finished before)" "$T/jobsint2.out")
[ -n "$said" ] && [ "$said" = "$kept" ] && [ "$kept" -lt 4 ] ||
    die "--jobs 2 interrupted: the message said '${said:-nothing}' members done, the resume kept $kept: $(cat "$T/jobsint.out")"
same_tree "$T/serial" "$d" "--jobs 2 interrupted + resume DIR vs serial"

# a finished ensemble again: everything kept, same files
$DRYFRAC ensemble $P $E -o "$T/serial" > "$T/keep.out" 2>&1 || die "re-run of a finished ensemble failed"
[ "$(grep -c 'kept' "$T/keep.out")" -eq 4 ] || die "finished ensemble: not all members kept"
same_tree "$T/jobs" "$T/serial" "finished ensemble re-run"

# another specification on the same DIR: exit 2, nothing changed
(cd "$T/serial" && find . -type f | sort | xargs md5sum) > "$T/before"
$DRYFRAC ensemble $P --seeds 1-3 --sweep water.d_g=0.100,0.050 -o "$T/serial" > "$T/other.out" 2>&1; rc=$?
[ $rc -eq 2 ] || die "other seeds on an ensemble dir: exit $rc, expected 2"
grep -q "another ensemble" "$T/other.out" || die "other seeds: message $(cat "$T/other.out")"
$DRYFRAC ensemble $P -s run.seed=5 $E -s water.E_p=0.02 -o "$T/serial" > "$T/other2.out" 2>&1; rc=$?
[ $rc -eq 2 ] || die "other parameters on an ensemble dir: exit $rc, expected 2"
$DRYFRAC resume "$T/serial" --until 5 > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || die "resume --until on an ensemble dir: exit $rc, expected 2"
(cd "$T/serial" && find . -type f | sort | xargs md5sum) > "$T/after"
cmp -s "$T/before" "$T/after" || die "a refused ensemble command changed files"
$DRYFRAC ensemble $P --seeds 3-1 -o "$T/bad" > /dev/null 2>&1; [ $? -eq 2 ] || die "--seeds 3-1 accepted"
[ ! -e "$T/bad" ] || die "--seeds 3-1 left a directory"

# finished members whose checkpoints were deleted (to keep or move only their results)
# are kept, not run again over their outputs; one copied in with other parameters is refused
cp -r "$T/serial" "$T/nock" && rm -rf "$T/nock/figures"
find "$T/nock" -name checkpoint.h5 -delete
(cd "$T/nock" && find . -type f -path './water*' | sort | xargs md5sum) > "$T/nock.before"
$DRYFRAC resume "$T/nock" > "$T/nock.out" 2>&1 || die "resume of members without checkpoints failed: $(tail -1 "$T/nock.out")"
[ "$(grep -c 'kept (finished before)' "$T/nock.out")" -eq 4 ] || die "members without checkpoints not kept: $(cat "$T/nock.out")"
(cd "$T/nock" && find . -type f -path './water*' | sort | xargs md5sum) | cmp -s - "$T/nock.before" ||
    die "members without checkpoints were changed"
cmp -s "$T/nock/ensemble_depth.tsv" "$T/serial/ensemble_depth.tsv" || die "members without checkpoints: other averages"
# the member alone: already finished, nothing changed (not "start it again with --force")
$DRYFRAC resume "$T/nock/water.d_g=0.050/seed=2" > "$T/nock1.out" 2>&1 && grep -q 'already finished' "$T/nock1.out" ||
    die "resume of a finished run without checkpoint: $(cat "$T/nock1.out")"
(cd "$T/nock" && find . -type f -path './water*' | sort | xargs md5sum) | cmp -s - "$T/nock.before" ||
    die "resume of a finished member without checkpoint changed files"
sed -i 's/^seed = 1$/seed = 9/' "$T/nock/water.d_g=0.100/seed=1/params.ini"
$DRYFRAC resume "$T/nock" > "$T/nock2.out" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q 'holds another run' "$T/nock2.out" || die "a member with another seed: exit $rc, $(tail -2 "$T/nock2.out")"
echo "members without checkpoints: kept unchanged; one with another seed refused"

# a damaged ensemble table is refused by figures with file, line and column named
# (the reader parsed it with atof: 'x' plotted as 0)
cp -r "$T/serial" "$T/dmg" && rm -rf "$T/dmg/figures"
awk -F'\t' 'BEGIN { OFS = "\t" } NR == 5 { $6 = "x" } { print }' "$T/serial/ensemble_depth.tsv" > "$T/dmg/ensemble_depth.tsv"
$DRYFRAC figures "$T/dmg" > /dev/null 2> "$T/dmg.err"; rc=$?
[ $rc -eq 2 ] && grep -q "ensemble_depth.tsv:5:6: column 'mean_broken': expected one finite number, got 'x'" "$T/dmg.err" ||
    die "damaged ensemble_depth.tsv: exit $rc, $(cat "$T/dmg.err")"

[ $fail -eq 0 ] && echo "t_ensemble: ok (serial = --jobs 2 = mpirun -np 2 = interrupted+continued)"
exit $fail
