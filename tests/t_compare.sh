#!/bin/sh
# t_compare.sh — `dryfrac compare DIR_A DIR_B` on two tiny ensembles of hand-written run
# directories (params.ini from a real 4x4x10 run, cracks.tsv and depth_stats.tsv written
# here): identical ensembles (one an ensemble directory with ensemble.ini, the other a
# plain directory of runs) -> exit 0, every z = 0, chi2 = 0 with p = 1, and the means
# computed by hand (total breaks, cells of a cross-section cut in two); 100 extra late
# breaks per member -> exit 1, total_breaks DIFF while the breaks up to 150 h stay ok;
# a missing file, an unfinished run, a sweep of two values, mismatched lattices -> exit 2
# with one line naming the file or the key, and nothing on stdout.
set -u
DRYFRAC=${DRYFRAC:-build/dryfrac}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
T=$(mktemp -d /tmp/dryfrac_t_compare.XXXXXX)
trap 'rm -rf "$T"' EXIT
fail=0
die() { echo "FAIL: $*"; fail=1; }

$DRYFRAC run -s lattice.N_x=4 -s lattice.N_y=4 -s lattice.N_z=10 -s time.t_end_h=1 -s run.threads=1 \
    -s run.vtk_times= -o "$T/proto" > "$T/proto.out" 2>&1 || { cat "$T/proto.out"; die "prototype run failed"; }
# the members pretend to be finished 200 h runs of this lattice
sed 's/^t_end_h = .*/t_end_h = 200/' "$T/proto/params.ini" > "$T/params.ini"
grep -q '^t_end_h = 200$' "$T/params.ini" || die "params.ini has no t_end_h line"

# member DIR I SHIFT: member I (1..4) of an ensemble; SHIFT extra breaks at t = 170 h
member() {
    mkdir -p "$1"
    cp "$T/params.ini" "$1/params.ini"
    printf 't_h\tstep\tX\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc\n' > "$1/cracks.tsv"
    awk -v i="$2" -v shift="$3" 'BEGIN {
        OFS = "\t"
        print 0, 0, 1, 3, 0, 1, 0, 0, 0                    # the initial break
        n = 10 + 3 * i                                     # vertical springs: no cells cut
        for (j = 0; j < n; j++) print 80 + 5 * j, 800 + 50 * j, 0, 0, j % 10, 0, 0, 1, 1.01
        if (i % 2) {                                       # odd members: plane 0 cut between X = 1 and 2
            for (Y = 0; Y <= 4; Y++) print 85, 850, 1, Y, 0, 1, 0, 0, 1.02
            for (Y = 0; Y <= 3; Y++) print 85, 850, 1, Y, 0, 1, 1, 0, 1.02
            for (Y = 1; Y <= 4; Y++) print 85, 850, 1, Y, 0, 1, -1, 0, 1.02
        }
        for (j = 0; j < shift; j++) print 170, 1700, 0, 0, 9, 0, 0, 1, 1.01
    }' | sort -t "$(printf '\t')" -k1,1g -s >> "$1/cracks.tsv"     # in time order, as a run writes them
    awk -v i="$2" 'BEGIN {
        OFS = "\t"
        print "t_h", "Z", "z_cm", "broken_cum", "broken_interval", "energy", "dtheta_dz", "theta_L"
        for (Z = 0; Z <= 10; Z++) print 0, Z, Z * 0.25, Z ? 0 : 1, Z ? 0 : 1, 0, 0, 0.5
        for (Z = 0; Z <= 10; Z++) {
            c = Z == 0 ? 60 + i : Z <= 6 ? int(100 * (Z * 0.25) ^ (-0.7) + 2 * i) : 0
            print 200, Z, Z * 0.25, c, 0, 1e-9, 1e-5, 0.1
        }
    }' > "$1/depth_stats.tsv"
}
ensemble() { # DIR SHIFT: an ensemble directory of 4 seeds
    for i in 1 2 3 4; do member "$1/seed=$i" $i "$2"; done
    cp "$T/params.ini" "$1/params.ini"
    printf '# dryfrac ensemble (hand-written)\nsweep_key = \nsweep_values = \nseeds = 1,2,3,4\n' > "$1/ensemble.ini"
}
ensemble "$T/A" 0
mkdir "$T/B" && cp -r "$T/A/seed=1" "$T/A/seed=2" "$T/A/seed=3" "$T/A/seed=4" "$T/B/"   # a plain directory of runs

# 1. identical ensembles
$DRYFRAC compare "$T/A" "$T/B" > "$T/same.tsv" 2> "$T/same.err"; rc=$?
cat "$T/same.tsv" "$T/same.err"
[ $rc -eq 0 ] || die "identical ensembles: exit $rc (want 0)"
[ "$(head -1 "$T/same.tsv")" = "$(printf 'metric\tn_A\tmean_A\tsem_A\tn_B\tmean_B\tsem_B\tdiff\tz\tverdict')" ] || die "header"
# 11 scalar metrics + 11 layers + the chi2 row (7 layers with a spread: Z = 7..10 hold no breaks)
[ "$(awk 'NR > 1' "$T/same.tsv" | wc -l)" -eq 23 ] || die "expected 23 rows"
nz=$(awk -F'\t' 'NR > 1 && $1 !~ /^layer_chi2/ && ($9 != "0" || $10 != "ok" || $2 != 4 || $5 != 4)' "$T/same.tsv" | wc -l)
[ "$nz" -eq 0 ] || die "identical ensembles: $nz rows with z != 0, a DIFF or n != 4"
awk -F'\t' '$1 == "layer_chi2_dof=7" && $8 == "0" && $9 == "1" && $10 == "ok" {f = 1} END {exit !f}' "$T/same.tsv" ||
    die "identical ensembles: chi2 row is not 'layer_chi2_dof=7 ... 0 1 ok'"
# hand-computed means: total breaks (13+13, 16, 19+13, 22) -> 24; onset 80 h; cells at z = 0.1 (Z = 0):
# 2,1,2,1 (sem sqrt(1/3)/2); crack depth 1.5 cm (layer 6 holds 75 + 2i of the ~266 of layer 1)
awk -F'\t' '$1 == "total_breaks" && $3 == 24 && $6 == 24 {a++} $1 == "onset_h" && $3 == 80 {a++}
            $1 == "cells_z=0.1" && $3 == 1.5 && $4 == 0.288675 {a++} $1 == "cells_z=0.6" && $3 == 1 {a++}
            $1 == "layer_Z=0" && $3 == 62.5 {a++} $1 == "crack_depth_cm" && $3 == 1.5 {a++}
            END {exit a != 6}' "$T/same.tsv" || die "identical ensembles: a mean differs from the hand computation"
# breaks up to 90 h: 3 (80, 85, 90) of the vertical ones + 13 cut springs in odd members -> (16, 3, 16, 3): 9.5
awk -F'\t' '$1 == "breaks_by_90h" && $3 == 9.5 {f = 1} END {exit !f}' "$T/same.tsv" || die "breaks_by_90h mean"
grep -q '^compare: 11 of 11 scalar metrics within 2 combined standard errors; layer profile chi2 = 0 / dof 7, p = 1$' \
    "$T/same.err" || die "summary line"

# 2. 100 extra breaks at 170 h in every member of C: total_breaks DIFF, breaks up to 150 h and layers ok
ensemble "$T/C" 100
$DRYFRAC compare "$T/A" "$T/C" > "$T/shift.tsv" 2> "$T/shift.err"; rc=$?
cat "$T/shift.err"
[ $rc -eq 1 ] || die "shifted total breaks: exit $rc (want 1)"
awk -F'\t' '$1 == "total_breaks" && $8 == 100 && $9 > 2 && $10 == "DIFF" {f = 1} END {exit !f}' "$T/shift.tsv" ||
    die "total_breaks not marked DIFF: $(grep total_breaks "$T/shift.tsv")"
[ "$(awk -F'\t' '$10 == "DIFF"' "$T/shift.tsv" | wc -l)" -eq 1 ] || die "only total_breaks may differ"
grep -q '^compare: 10 of 11 scalar' "$T/shift.err" || die "summary: want 10 of 11"

# 3. a missing file
cp -r "$T/A" "$T/M" && rm "$T/M/seed=3/depth_stats.tsv"
$DRYFRAC compare "$T/A" "$T/M" > "$T/miss.out" 2> "$T/miss.err"; rc=$?
[ $rc -eq 2 ] || die "missing file: exit $rc (want 2)"
grep -q 'seed=3/depth_stats.tsv' "$T/miss.err" || die "missing file not named: $(cat "$T/miss.err")"
[ "$(wc -l < "$T/miss.err")" -eq 1 ] || die "missing file: want one line on stderr"
[ -s "$T/miss.out" ] && die "missing file: something on stdout"

# 4. an unfinished run (last rows at 57 h) and a malformed row
cp -r "$T/A" "$T/U" && sed -i 's/^200\t/57\t/' "$T/U/seed=2/depth_stats.tsv"
$DRYFRAC compare "$T/U" "$T/A" > /dev/null 2> "$T/unf.err"; rc=$?
[ $rc -eq 2 ] && grep -q 'seed=2/depth_stats.tsv.*not a finished run' "$T/unf.err" || die "unfinished run: exit $rc, $(cat "$T/unf.err")"
cp -r "$T/A" "$T/X" && sed -i '5s/.*/85\tx\t1/' "$T/X/seed=4/cracks.tsv"
$DRYFRAC compare "$T/A" "$T/X" > /dev/null 2> "$T/bad.err"; rc=$?
[ $rc -eq 2 ] && grep -q 'seed=4/cracks.tsv' "$T/bad.err" || die "malformed cracks.tsv: exit $rc, $(cat "$T/bad.err")"

# 5. an ensemble sweeping two values is refused
cp -r "$T/A" "$T/S" && printf 'sweep_key = water.d_g\nsweep_values = 0.1,0.05\nseeds = 1,2\n' > "$T/S/ensemble.ini"
$DRYFRAC compare "$T/S" "$T/A" > /dev/null 2> "$T/sweep.err"; rc=$?
[ $rc -eq 2 ] && grep -q 'water.d_g over 2 values' "$T/sweep.err" || die "sweep: exit $rc, $(cat "$T/sweep.err")"

# 6. mismatched lattices (each params.ini itself valid: L_x = N_x a0, a0 = L_z / N_z = 0.25 cm)
cp -r "$T/B" "$T/L" && for i in 1 2 3 4; do
    sed -i -e 's/^N_x = 4$/N_x = 5/' -e 's/^L_x = 1$/L_x = 1.25/' "$T/L/seed=$i/params.ini"
done
grep -q '^L_x = 1.25$' "$T/L/seed=1/params.ini" || die "fixture: no L_x = 1 line to change"
$DRYFRAC compare "$T/A" "$T/L" > "$T/lat.out" 2> "$T/lat.err"; rc=$?
[ $rc -eq 2 ] || die "mismatched lattice: exit $rc (want 2)"
grep -q 'lattice.N_x = 4 in .* 5 in ' "$T/lat.err" || die "mismatched lattice not named: $(cat "$T/lat.err")"
[ -s "$T/lat.out" ] && die "mismatched lattice: something on stdout"
# ... also within one ensemble
cp -r "$T/B" "$T/L2" && sed -i -e 's/^N_z = 10$/N_z = 12/' -e 's/^L_z = 2.5$/L_z = 3/' "$T/L2/seed=2/params.ini"
grep -q '^L_z = 3$' "$T/L2/seed=2/params.ini" || die "fixture: no L_z = 2.5 line to change"
$DRYFRAC compare "$T/L2" "$T/A" > /dev/null 2> "$T/lat2.err"; rc=$?
[ $rc -eq 2 ] && grep -q 'lattice.N_z = 10 in .* 12 in ' "$T/lat2.err" || die "mismatched lattice within B: exit $rc, $(cat "$T/lat2.err")"

# 7. usage errors
$DRYFRAC compare "$T/A" > /dev/null 2>&1; [ $? -eq 2 ] || die "one DIR: want exit 2"
$DRYFRAC compare "$T/A" "$T/B" --alpha-zmin 1 --alpha-zmax 0.5 > /dev/null 2>&1; [ $? -eq 2 ] || die "zmax < zmin: want exit 2"
$DRYFRAC compare "$T/A" "$T/B" --bogus > /dev/null 2>&1; [ $? -eq 2 ] || die "unknown flag: want exit 2"

# 7. one run against an ensemble: its sem is the ensemble's std, with a warning; two single runs refused
mkdir "$T/one" && cp -r "$T/A/seed=1" "$T/one/seed=1" && mkdir "$T/one2" && cp -r "$T/A/seed=2" "$T/one2/seed=2"
$DRYFRAC compare "$T/one" "$T/A" > "$T/one.out" 2> "$T/one.err"; rc=$?
[ $rc -le 1 ] && grep -q "'$T/one' holds one run" "$T/one.err" || die "one run: exit $rc, $(cat "$T/one.err")"
# total_breaks: sem_A (col 4) equals B's sem x sqrt(n_B) (cols 7, 5)
awk -F'\t' '$1 == "total_breaks" { d = $4 - $7 * sqrt($5); exit !(d < 1e-6 * $4 && d > -1e-6 * $4 && $4 > 0) }' "$T/one.out" ||
    die "one run: sem_A is not B's std: $(grep total_breaks "$T/one.out")"
$DRYFRAC compare "$T/one" "$T/one2" > /dev/null 2> "$T/one2.err"; rc=$?
[ $rc -eq 2 ] && grep -q 'one run each' "$T/one2.err" || die "two single runs: exit $rc, $(cat "$T/one2.err")"

[ $fail -eq 0 ] && echo "t_compare: ok"
exit $fail
