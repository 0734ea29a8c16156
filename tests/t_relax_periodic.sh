#!/bin/sh
# t_relax_periodic.sh — `dryfrac relax -s lattice.boundary_xy=periodic` (docs/periodic.md):
# energy and relaxed periods of two small periodic lattices under a depth profile
# against LAMMPS (boundary p p f, fix box/relax x 0.0 y 0.0; bench/lammps/periodic.sh,
# values stored here, LAMMPS run live too when lmp is installed) to 1e-8 relative;
# the same result on 1 and 2 threads; lattice.vtu read back (meshio) with the
# wrapped connectivity and the periods; the coupled run with the default rule (fast)
# runs; N_x < 3 refused (exit 2, one line, nothing written).
set -u
D=${DRYFRAC:-build/dryfrac}
PY=/usr/bin/python3
here=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_tper.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
fail=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }

theta() { # $1 file, $2 N_z, $3 centre: the issue-3 profile (bench/lammps/make_data.py)
    printf 'Z\ttheta_L\n' > "$1"
    awk -v n="$2" -v c="$3" 'BEGIN{for(z=0;z<=n;z++) printf "%d\t%.17g\n", z, 0.05+0.45/(1+exp(-(z-c)/1.5))}' >> "$1"
}
# NX NY NZ centre, LAMMPS energy, L_x, L_y (lmp 20220106, bench/lammps/periodic.sh, 2026-12-20)
for case in "5 4 6 3 0.17955814741178266 4.77460596534576 3.8196847722766138" \
            "3 7 5 1.5 0.11396164307767713 2.8989033164809959 6.7641077384556558"; do
    set -- $case
    theta "$T/th.tsv" "$3" "$4"
    out="$T/r_$1_$2_$3"
    "$D" relax -s lattice.N_x="$1" -s lattice.N_y="$2" -s lattice.N_z="$3" -s lattice.boundary_xy=periodic \
        -s elastic.tol_force=1e-12 --theta "$T/th.tsv" -o "$out" > "$T/log" 2>&1 || { bad "relax $1x$2x$3"; cat "$T/log"; continue; }
    awk -F'\t' -v E="$5" -v X="$6" -v Y="$7" 'function rel(a, b) { return (a > b ? a - b : b - a) / b }
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i }
        NR == 2 { e = rel($c["energy"], E); x = rel($c["period_x"], X); y = rel($c["period_y"], Y)
                  printf "  %s: energy %.3g, period_x %.3g, period_y %.3g (relative to LAMMPS)\n", FILENAME, e, x, y
                  exit !(e < 1e-8 && x < 1e-8 && y < 1e-8) }' "$out/relax.tsv" \
        && ok "$1x$2x$3 periodic: energy and periods = LAMMPS to 1e-8" || bad "$1x$2x$3 vs LAMMPS"
done
if command -v lmp > /dev/null 2>&1 && [ -f "$here/../bench/lammps/periodic.sh" ]; then
    BUILD_REL=$(realpath --relative-to="$here/.." "$(dirname "$D")")
    TMPDIR="$T" sh "$here/../bench/lammps/periodic.sh" 5 4 6 3 "$BUILD_REL" > "$T/lmp.log" 2>&1 \
        && ok "LAMMPS live: $(tr '\n' ';' < "$T/lmp.log")" || { bad "LAMMPS live"; cat "$T/lmp.log"; }
else
    echo "skip: LAMMPS live comparison (no lmp)"
fi

# thread-count invariance (the period gradient is summed per plane, in plane order)
theta "$T/th.tsv" 6 3
S="-s lattice.N_x=5 -s lattice.N_y=4 -s lattice.N_z=6 -s lattice.boundary_xy=periodic -s elastic.tol_force=1e-11"
"$D" relax $S -s run.threads=1 --theta "$T/th.tsv" -o "$T/t1" > /dev/null 2>&1 &&
"$D" relax $S -s run.threads=2 --theta "$T/th.tsv" -o "$T/t2" > /dev/null 2>&1 &&
[ "$(cut -f1-4,6- "$T/t1/relax.tsv")" = "$(cut -f1-4,6- "$T/t2/relax.tsv")" ] &&
    cmp -s "$T/t1/lattice.vtu" "$T/t2/lattice.vtu" && ok "1 and 2 threads: same relax.tsv and lattice.vtu" || bad "threads"

# lattice.vtu: N_x N_y (N_z+1) points, every slot of the periodic stencil a line to the wrapped node
if $PY -c 'import meshio' 2> /dev/null; then
    $PY - "$T/t1" <<'PY' && ok "lattice.vtu read back (meshio): counts, wrapped connectivity, periods" || bad "periodic lattice.vtu"
import sys, re, meshio, numpy as np
d = sys.argv[1]
m = meshio.read(d + '/lattice.vtu')
nx, ny, nz = 5, 4, 7
assert m.points.shape == (nx * ny * nz, 3), m.points.shape
D = np.array([(1,0,0),(0,1,0),(0,0,1),(1,1,0),(1,-1,0),(1,0,1),(1,0,-1),(0,1,1),(0,1,-1)])
per_dir = [nx * ny * (nz - (D[k][2] != 0)) for k in range(9)]
c, dirs = m.cells[0].data, m.cell_data['direction'][0]
assert list(np.bincount(dirs, minlength=9)) == per_dir, np.bincount(dirs)
ijk = lambda i: np.stack([i % nx, i // nx % ny, i // (nx * ny)], axis=1)
step = (ijk(c[:, 1]) - ijk(c[:, 0]) - D[dirs]) % [nx, ny, 1000]
assert (step == 0).all(), 'connectivity (mod the periods)'
hdr, row = [l.split('\t') for l in open(d + '/relax.tsv').read().split('\n')[:2]]
row = dict(zip(hdr, row))
txt = open(d + '/lattice.vtu', 'rb').read(3000).decode('latin-1')
p = [float(v) for v in re.search(r'Name="period"[^>]*>([^<]*)<', txt).group(1).split()]
assert np.allclose(p, [float(row['period_x']), float(row['period_y'])], rtol=1e-15, atol=0), p
PY
else
    bad "no meshio for $PY (./setup.sh installs python3-meshio)"
fi

# the coupled run on a periodic lattice with the default rule (fast, since 2026-12-20;
# tests/t_run_periodic.sh has its checks); N_x < 3 refused
"$D" run -s lattice.N_x=6 -s lattice.N_y=6 -s lattice.N_z=6 -s lattice.boundary_xy=periodic -s run.progress=off \
    -o "$T/run" > "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 0 ] && [ "$(wc -l < "$T/run/cracks.tsv")" -gt 1 ] \
    && ok "run (relax = fast) on periodic: $(($(wc -l < "$T/run/cracks.tsv") - 1)) breaks" || { bad "run periodic: rc $rc"; cat "$T/err"; }
"$D" relax -s lattice.N_x=2 -s lattice.N_y=6 -s lattice.N_z=6 -s lattice.boundary_xy=periodic --theta "$T/th.tsv" \
    -o "$T/n2" > "$T/out" 2> "$T/err"
rc=$?
[ $rc -eq 2 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && [ ! -e "$T/n2" ] && ok "N_x = 2 periodic refused: $(cat "$T/err")" \
    || { bad "N_x = 2: rc $rc"; cat "$T/err"; }
exit $fail
