#!/bin/sh
# t_polygons.sh — `dryfrac polygons` and its figures on synthetic run directories
# with known answers: a 5x5-node square grid of cracks on a 20x20 plane (Z = 3 of
# N_z = 6), laterally periodic (16 cells, n = 4, 16 X junctions, V-E+F = 0) and
# moved across the seam (the same network), and free (interior cells n = 4); and
# the bad-input cases (exit 2, one line, nothing written); the periodic path under valgrind.
D=${DRYFRAC:-build/dryfrac}
W=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_tpoly.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 1
fail=0
die() { echo "FAIL: $*"; fail=$((fail+1)); }

# run directory $1: boundary $2, nodes a row $3 (= N_x if periodic, N_x+1 if free), offset $4
mkrun() {
    mkdir -p "$1"
    nx=$3; [ "$2" = free ] && nx=$(($3 - 1))
    printf '[lattice]\nN_x = %d\nN_y = %d\nN_z = 6\nL_x = %s\nL_y = %s\nL_z = 0.3\nboundary_xy = %s\n' \
        "$nx" "$nx" "$(awk -v n="$nx" 'BEGIN { print n * 0.05 }')" "$(awk -v n="$nx" 'BEGIN { print n * 0.05 }')" "$2" > "$1/params.ini"
    # every in-plane spring of plane 3 that crosses a grid line between X%5 = o and o+1
    awk -v n="$3" -v o="$4" -v per="$2" 'BEGIN {
        print "t_h\tstep\tX\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc"
        split("1 0 0 1 1 1 1 -1", d, " ")
        for (Y = 0; Y < n; Y++) for (X = 0; X < n; X++) for (k = 0; k < 4; k++) {
            dx = d[2*k+1]; dy = d[2*k+2]; X2 = X + dx; Y2 = Y + dy
            if (per != "periodic" && (X2 >= n || Y2 < 0 || Y2 >= n)) continue
            cx = dx && (X % 5 == o); cy = (dy == 1 && Y % 5 == o) || (dy == -1 && (Y + 4) % 5 == o)
            if (cx || cy) printf "1\t1\t%d\t%d\t3\t%d\t%d\t0\t1.5\n", X, Y, dx, dy
        } }' > "$1/cracks.tsv"
}

# column $2 of polygons.tsv (by name) in the row of plane $3, directory $1
col() { awk -F'\t' -v c="$2" -v z="$3" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } $2 == z { print $k }' "$1/polygons.tsv"; }
expect() { [ "$(col "$1" "$2" "$3")" = "$4" ] || die "$1 Z=$3 $2 = '$(col "$1" "$2" "$3")', want $4"; }

mkrun per periodic 20 4
"$D" polygons per -o per_out > out.txt 2>&1 || { cat out.txt; die "polygons on a periodic run failed"; }
for z in 2 3 4; do   # planes 2 and 4 see plane 3's cracks through the +-1 window
    expect per_out net_cells $z 16; expect per_out net_counted $z 16; expect per_out net_side $z 0
    expect per_out net_sides_mean $z 4; expect per_out junctions $z 16; expect per_out frac_deg4 $z 1
    expect per_out euler $z 0; expect per_out net_sqrtA_L $z 2
done
expect per_out net_cells 0 1; expect per_out n_cells 3 16; expect per_out mean_sides 3 4
n4=$(awk -F'\t' '$1 == 3 && $5 == 4' per_out/cells.tsv | wc -l)
[ "$n4" -eq 16 ] || die "cells.tsv: $n4 cells of 4 sides in plane 3, want 16"
# the options beside the tables: the defaults, and --min-nodes as given
grep -q '^min_nodes = 4$' per_out/polygons_options.ini && grep -q '^t_h = 200$' per_out/polygons_options.ini ||
    die "polygons_options.ini: $(cat per_out/polygons_options.ini)"
"$D" polygons per -o per_m9 --min-nodes 9 > out.txt 2>&1 && grep -q '^min_nodes = 9$' per_m9/polygons_options.ini ||
    die "--min-nodes 9: polygons_options.ini $(cat per_m9/polygons_options.ini 2>&1)"
area=$(awk -F'\t' '$1 == 3 { a += $4 } END { printf "%.12g", a }' per_out/cells.tsv)
[ "$area" = 1 ] || die "cells.tsv: the areas of plane 3 sum to $area cm2, want 1 (20x20 nodes of 0.05 cm)"
nx=$(awk -F'\t' '$1 == 3 && $5 == 4 && $7 == 90 && $8 == 90 && $9 == 90' per_out/junctions.tsv | wc -l)
[ "$nx" -eq 16 ] || die "junctions.tsv: $nx X junctions (4 x 90 deg) in plane 3, want 16"
[ -e per/polygons.tsv ] && die "-o OUT wrote into the run directory"
# the periodic path and gap closing under valgrind (t_valgrind.sh runs a free one); not for ASan builds
if ! ldd "$D" 2>/dev/null | grep -q libasan; then
    valgrind -q --leak-check=full --errors-for-leak-kinds=definite,indirect --error-exitcode=9 \
        "$D" polygons per -o vg_out --close-gaps 3 > out.txt 2>&1 || { cat out.txt; die "valgrind: polygons on a periodic run"; }
fi

mkrun seam periodic 20 1   # the same grid moved by three nodes: its lines cross the seam
"$D" polygons seam -o seam_out --z 0.15 > out.txt 2>&1 || { cat out.txt; die "polygons on the moved grid failed"; }
[ "$(awk -F'\t' 'NR > 1 { $1 = ""; print }' seam_out/polygons.tsv)" = "$(awk -F'\t' 'NR > 1 && $2 == 3 { $1 = ""; print }' per_out/polygons.tsv)" ] ||
    die "the grid moved across the seam gives another network"
[ "$(wc -l < seam_out/polygons.tsv)" -eq 2 ] || die "--z 0.15 should give the one plane Z = 3"

mkrun free free 21 2       # 21 nodes a row: 3x3 cells of 5x5 nodes inside, 16 cut ones (3 or 5 wide) along the sides
"$D" polygons free -o free_out > out.txt 2>&1 || { cat out.txt; die "polygons on a free run failed"; }
expect free_out net_side 3 16; expect free_out net_counted 3 9; expect free_out net_sides_mean 3 4; expect free_out euler 3 1

# figures of a polygon analysis
"$D" figures per_out > out.txt 2>&1 || { cat out.txt; die "figures on a polygons output failed"; }
for f in polygon_map polygon_hist polygon_depth; do
    [ -s "per_out/figures/$f.png" ] && [ -s "per_out/figures/$f.gp" ] || die "figures: no $f.png"
done

# bad input: exit 2, one line "dryfrac: error: ...", nothing written
bad() {
    pat=$1; dir=$2; shift 2
    before=$(ls -R "$dir" 2>/dev/null | md5sum)
    "$D" polygons "$dir" "$@" > stdout 2> stderr; rc=$?
    [ "$rc" -eq 2 ] || { die "[polygons $dir $*]: exit $rc, want 2"; return; }
    [ "$(wc -l < stderr)" -eq 1 ] && grep -q "^dryfrac: error: " stderr && grep -qF -- "$pat" stderr ||
        die "[polygons $dir $*]: message '$(cat stderr)' lacks '$pat'"
    [ -s stdout ] && die "[polygons $dir $*]: wrote to stdout"
    [ "$(ls -R "$dir" 2>/dev/null | md5sum)" = "$before" ] || die "[polygons $dir $*]: wrote into $dir"
    [ -e bad_out ] && die "[polygons $dir $*]: created -o bad_out"
}
mkdir nocracks && cp per/params.ini nocracks/
bad "has no cracks.tsv" nocracks
bad "outside the sample" per --z 0.1,0.31
bad "outside the sample" per --z -0.05 -o bad_out
bad "expected comma-separated depths" per --z 0.1x
mkrun tiny periodic 2 0
bad "a periodic run needs N_x, N_y >= 3" tiny
sed 's/= periodic/= twisted/' per/params.ini > per/p && mv per/p per/params.ini
bad "lattice.boundary_xy = 'twisted': must be free or periodic" per
bad "exists already" free -o per_out
bad "not a dryfrac run directory" nosuchdir
bad "--close-gaps 'x': must be a number >= 0" per --close-gaps x

# a section without cells or junctions (one crack line across a free plane): polygons then
# figures must still succeed, without the depth figure (gnuplot refuses a panel of no
# points: figures exited 3)
mkdir -p line
printf '[lattice]\nN_x = 8\nN_y = 8\nN_z = 6\nL_x = 0.4\nL_y = 0.4\nL_z = 0.3\n' > line/params.ini
awk 'BEGIN { print "t_h\tstep\tX\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc"
    for (Y = 0; Y <= 3; Y++) printf "1\t1\t4\t%d\t0\t1\t0\t0\t1.5\n", Y }' > line/cracks.tsv
"$D" polygons line > out.txt 2>&1 || { cat out.txt; die "polygons on a section without cells failed"; }
"$D" figures line > out.txt 2>&1; rc=$?
[ $rc -eq 0 ] || { cat out.txt; die "figures after polygons on a section without cells: exit $rc"; }
[ -e line/figures/polygon_depth.png ] && die "polygon_depth.png drawn without any counted cell"
[ -s line/figures/polygon_map.png ] || die "polygon_map.png missing for the section without cells"

[ "$fail" -eq 0 ] && echo "t_polygons: ok"
[ "$fail" -eq 0 ]
