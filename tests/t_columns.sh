#!/bin/sh
# t_columns.sh — column statistics of an ensemble (issue 14; src/sim/ens_columns.c):
# `dryfrac polygons ENSDIR` on a small periodic ensemble (12x12x8, 2 seeds x 2 d_g)
# analyses every member and writes ensemble_columns.tsv; its means are checked against
# an independent awk over the members' polygons.tsv (cell area, sides at a plane) and
# front.tsv (the front's passage time and speed at z = 0.1 cm, linear between rows);
# `dryfrac figures ENSDIR` draws the three column figures; an unfinished member, or -o
# with an ensemble, is refused with exit 2, one line and nothing written; with
# --finished the finished members alone are averaged (the partial table checked
# against the full one and against the lone seed), and their figures drawn; the column
# figures leave out the depths with fewer than 3 cells per member (a synthetic table); a
# member holding another run than the ensemble's is refused; columns_sweep (cell area
# against d_g at fixed depths) from a synthetic table.
D=${DRYFRAC:-build/dryfrac}
D=$(cd "$(dirname "$D")" && pwd)/$(basename "$D")
W=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_tcol.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 1
fail=0
ok() { echo "ok: $*"; }
die() { echo "FAIL: $*"; fail=$((fail+1)); }

"$D" ensemble -s lattice.N_x=12 -s lattice.N_y=12 -s lattice.N_z=8 -s lattice.L_x=0.6 -s lattice.L_y=0.6 \
    -s lattice.L_z=0.4 -s lattice.boundary_xy=periodic -s run.progress=off -s run.vtk_times= \
    --seeds 1-2 --sweep water.d_g=0.100,0.030 --jobs 2 -o ens > log 2>&1 || { die "ensemble"; cat log; exit 1; }
cp -r ens bad
"$D" polygons ens > log 2>&1 && [ -s ens/ensemble_columns.tsv ] && ok "polygons ENSDIR" || { die "polygons ENSDIR"; cat log; }
rows=$(awk '!/^#/ && !/^sweep_value/' ens/ensemble_columns.tsv | wc -l)
[ "$rows" -eq 18 ] && ok "18 rows (2 d_g x 9 planes)" || die "ensemble_columns.tsv has $rows rows"
grep -q '^# dryfrac polygons .*min_nodes = 4, half_thickness = 1, close_gaps = 0$' ens/ensemble_columns.tsv &&
    grep -q '^min_nodes = 4$' "ens/water.d_g=0.100/seed=1/polygons_options.ini" &&
    ok "the options: a # line of ensemble_columns.tsv, polygons_options.ini per member" || die "the polygons options are not recorded"

# column C of ensemble_columns.tsv for sweep value V, plane Z
col() { awk -F'\t' -v v="$1" -v z="$2" -v c="$3" '/^#/ { next } $1 == "sweep_value" { for (i = 1; i <= NF; i++) k[$i] = i; next }
        $1 == v && $2 == z { print $k[c] }' ens/ensemble_columns.tsv; }
# the members' mean of polygons.tsv column C at plane Z (members with interior cells there)
pmean() { cat "ens/water.d_g=$1/seed=1/polygons.tsv" "ens/water.d_g=$1/seed=2/polygons.tsv" |
          awk -F'\t' -v z="$2" -v c="$3" '$1 == "t_h" { for (i = 1; i <= NF; i++) k[$i] = i; next }
          $k["Z"] == z && $k["net_counted"] > 0 { s += $k[c]; n++ } END { if (n) printf "%.10g\n", s / n; else print "nan" }'; }
close() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b; exit !(d <= 1e-8 * (m > 1 ? m : 1)) }'; }
for dg in 0.100 0.030; do
    for Z in 1 3; do
        a=$(col "$dg" "$Z" area_cm2_mean); b=$(pmean "$dg" "$Z" net_area_mean_cm2)
        close "$a" "$b" && ok "d_g $dg Z $Z: area $a = the members' mean" || die "d_g $dg Z $Z: area $a, members $b"
        a=$(col "$dg" "$Z" sides_mean); b=$(pmean "$dg" "$Z" net_sides_mean)
        close "$a" "$b" && ok "d_g $dg Z $Z: sides $a" || die "d_g $dg Z $Z: sides $a, members $b"
    done
    # the front at z = 0.1 cm (Z = 2): first passage, linear between rows, and the slope there
    fr=$(cat "ens/water.d_g=$dg/seed=1/front.tsv" "ens/water.d_g=$dg/seed=2/front.tsv" | awk -F'\t' -v z=0.1 '
        $1 == "t_h" { have = 0; pt = ""; next }
        !have && pt != "" && $2 >= z && pz < z { t += pt + ($1 - pt) * (z - pz) / ($2 - pz); v += ($2 - pz) / ($1 - pt); n++; have = 1 }
        { pt = $1; pz = $2 } END { printf "%.10g %.10g\n", t / n, v / n }')
    a=$(col "$dg" 2 t_front_h_mean); close "$a" "${fr% *}" && ok "d_g $dg: front passes z = 0.1 cm at $a h" || die "d_g $dg: t_front $a, awk ${fr% *}"
    a=$(col "$dg" 2 v_front_cm_h_mean); close "$a" "${fr#* }" && ok "d_g $dg: front speed $a cm/h" || die "d_g $dg: v_front $a, awk ${fr#* }"
done
[ "$(col 0.100 0 t_front_h_mean)" = nan ] && ok "no front passage at z = 0" || die "z = 0 has a front passage"

"$D" figures ens > log 2>&1 && [ -s ens/figures/columns_area.png ] && [ -s ens/figures/columns_shape.png ] &&
    [ -s ens/figures/columns_front.png ] && ok "figures: columns_area, columns_shape, columns_front" || { die "figures"; cat log; }

# bad input: an unfinished member (killed before its first checkpoint: no checkpoint and
# no run_stats.tsv; without the checkpoint alone it would be a finished member); -o with
# an ensemble
rm -f "bad/water.d_g=0.030/seed=2/checkpoint.h5" "bad/water.d_g=0.030/seed=2/run_stats.tsv"
"$D" polygons bad > log 2>&1; rc=$?
[ $rc -eq 2 ] && [ "$(wc -l < log)" -eq 1 ] && [ ! -e bad/ensemble_columns.tsv ] && [ ! -e "bad/water.d_g=0.100/seed=1/polygons.tsv" ] &&
    ok "unfinished member: exit 2, one line, nothing written" || { die "unfinished member: exit $rc"; cat log; }
# --finished: the same unfinished ensemble, its 3 finished members only. d_g 0.100 is the
# full ensemble's (both seeds); d_g 0.030 is seed 1's own polygons.tsv; the unfinished
# member is skipped and left alone; the figures of the partial ensemble say so
"$D" polygons bad --finished > log 2>&1 && grep -q "water.d_g=0.030/seed=2 has not finished: skipped" log &&
    grep -q "^# partial: 3 of the 4 members" bad/ensemble_columns.tsv && [ ! -e "bad/water.d_g=0.030/seed=2/polygons.tsv" ] &&
    ok "--finished: 3 of 4 members, the unfinished one skipped" || { die "--finished"; cat log; }
pcol() { awk -F'\t' -v v="$1" -v z="$2" -v c="$3" '/^#/ { next } $1 == "sweep_value" { for (i = 1; i <= NF; i++) k[$i] = i; next }
        $1 == v && $2 == z { print $k[c] }' bad/ensemble_columns.tsv; }
for Z in 1 3; do
    a=$(pcol 0.100 "$Z" area_cm2_mean); b=$(col 0.100 "$Z" area_cm2_mean)
    [ -n "$a" ] && [ "$a" = "$b" ] && ok "--finished: d_g 0.100 Z $Z area $a, as the whole ensemble's" || die "--finished: d_g 0.100 Z $Z: $a, whole $b"
    a=$(pcol 0.030 "$Z" area_cm2_mean); n=$(pcol 0.030 "$Z" n_members)
    b=$(awk -F'\t' -v z="$Z" '$1 == "t_h" { for (i = 1; i <= NF; i++) k[$i] = i; next }
        $k["Z"] == z && $k["net_counted"] > 0 { printf "%.10g\n", $k["net_area_mean_cm2"] }' "bad/water.d_g=0.030/seed=1/polygons.tsv")
    { [ "$n" -le 1 ] && { [ -z "$b" ] && [ "$a" = nan ] || close "$a" "$b"; }; } &&
        ok "--finished: d_g 0.030 Z $Z area ${a} from seed 1 alone (n_members $n)" || die "--finished: d_g 0.030 Z $Z: $a, seed 1 '$b', n $n"
done
"$D" figures bad > log 2>&1 && [ -s bad/figures/columns_area.png ] && grep -q "partial: 3 of 4 members" bad/figures/columns_area.gp &&
    ok "figures of a partial ensemble: the column figures, titled partial" || { die "figures of a partial ensemble"; cat log; }
rm -rf nofin && cp -r bad nofin && rm -f nofin/*/seed=*/checkpoint.h5 nofin/*/seed=*/run_stats.tsv nofin/ensemble_columns.tsv
"$D" polygons nofin --finished > log 2>&1; rc=$?
[ $rc -eq 2 ] && [ ! -e nofin/ensemble_columns.tsv ] && ok "--finished with no finished member: exit 2" || die "--finished, none finished: exit $rc"
"$D" polygons "ens/water.d_g=0.100/seed=1" --finished > log 2>&1; rc=$?
[ $rc -eq 2 ] && ok "--finished on one run: exit 2" || die "--finished on one run: exit $rc"
"$D" polygons ens -o out > log 2>&1; rc=$?
[ $rc -eq 2 ] && [ ! -e out ] && ok "-o with an ensemble: exit 2" || die "-o with an ensemble: exit $rc"

# a member directory holding another run (copied in from elsewhere: here F_c edited) is
# refused, exit 2, one line, nothing written; with --finished too
cp -r ens mism && rm -f mism/*/seed=*/polygons.tsv mism/ensemble_columns.tsv
sed -i 's/^F_c = .*/F_c = 0.004/' "mism/water.d_g=0.030/seed=1/params.ini"
for fin in "" --finished; do
    "$D" polygons mism $fin > log 2>&1; rc=$?
    [ $rc -eq 2 ] && [ "$(wc -l < log)" -eq 1 ] && grep -q "holds another run" log && [ ! -e mism/ensemble_columns.tsv ] &&
        [ -z "$(ls mism/*/seed=*/polygons.tsv 2>/dev/null)" ] &&
        ok "a member with other parameters: exit 2, one line, nothing written ${fin}" || { die "member with other parameters ${fin}: exit $rc"; cat log; }
done

# synthetic DIR VALUES ROWS EXPR: an ensemble directory holding only a synthetic
# ensemble_columns.tsv (sweep key water.d_g): for each sweep value v and each row "Z cells",
# z = 0.05 Z cm, two members, and every metric's mean the awk expression EXPR of Z and v
# (s.e. 0.1; the cells' s.e. 0.5)
synthetic() {
    mkdir "$1" && printf 'sweep_key = water.d_g\n' > "$1/ensemble.ini" || return 1
    {
        printf '# column statistics (synthetic)\n'
        printf 'sweep_value\tZ\tz_cm\tn_members\tcells_mean\tcells_sem'
        for m in area_cm2 sides p6 frac_Y frac_T area_cv sqrtA_L t_front_h v_front_cm_h sqrtA_v_cm2_h; do printf '\t%s_mean\t%s_sem' $m $m; done
        printf '\n'
        for v in $2; do
            for r in $3; do
                printf '%s\t%s\t%s\t2\t%s\t0.5' "$v" "${r%:*}" "$(awk -v z="${r%:*}" 'BEGIN { print 0.05 * z }')" "${r#*:}"
                a=$(awk -v Z="${r%:*}" -v v="$v" "BEGIN { print $4 }")
                for m in 1 2 3 4 5 6 7 8 9 10; do printf '\t%s\t0.1' "$a"; done
                printf '\n'
            done
        done
    } > "$1/ensemble_columns.tsv"
}

# the column figures leave out the depths with fewer than 3 cells per member (one cell is
# the whole section, two are bands), and break their lines there: a synthetic table with
# 5, 1, 4, 2, 6 cells at Z = 0..4 must draw Z = 0 | 2 | 4, a blank line between
synthetic fewcells 0.050 "0:5 1:1 2:4 3:2 4:6" "Z + 0.5"
"$D" figures fewcells > log 2>&1 && [ -s fewcells/figures/columns_shape.png ] &&
    [ "$(awk '/^#/ { next } { printf "%s,", NF ? $1 : "|" }' fewcells/figures/col_sides.dat)" = "0,|,0.1,|,0.2,|,|," ] &&
    [ "$(awk '!/^#/ && NF { n++ } END { print n }' fewcells/figures/col_cells.dat)" -eq 5 ] &&
    ok "column figures: depths with < 3 cells left out, the line broken there (the cells' own curve complete)" ||
    { die "column figures at depths with few cells"; cat log fewcells/figures/col_sides.dat; }
[ ! -e fewcells/figures/columns_sweep.png ] && ok "one sweep value: no columns_sweep figure" || die "columns_sweep of one sweep value"

# columns_sweep: cell area against d_g at z = 0.05, 0.1, 0.2, 0.4 cm (the nearest planes), the
# values in ascending order, the depths with < 3 cells left out (0.4 cm here: 1 cell); a
# synthetic table of three d_g in the order 0.100, 0.010, 0.030, area (Z + 1) d_g
synthetic sweep3 "0.100 0.010 0.030" "0:5 1:6 2:4 3:2 4:6 5:1 6:1 7:1 8:1" "(Z + 1) * v"
want="z=0.05:0.01,0.02;0.03,0.06;0.1,0.2;|z=0.1:0.01,0.03;0.03,0.09;0.1,0.3;|z=0.2:0.01,0.05;0.03,0.15;0.1,0.5;|"
"$D" figures sweep3 > log 2>&1 && [ -s sweep3/figures/columns_sweep.png ] &&
    got=$(awk '/^# z = / { printf "z=%s:", $4; next } NF { printf "%s,%s;", $1, $2; b = 0; next } !b { printf "|"; b = 1 }' \
          sweep3/figures/col_sweep.dat) && [ "$got" = "$want" ] &&
    ok "columns_sweep: area against d_g at fixed depths, ascending d_g, depths with < 3 cells left out" ||
    { die "columns_sweep: '$got'"; cat log; }

[ $fail -eq 0 ] || exit 1
echo "t_columns: ok"
