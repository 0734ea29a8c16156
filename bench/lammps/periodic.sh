#!/bin/sh
# periodic.sh -- issue 14: a laterally periodic lattice under a depth profile of
# shrinkage, dryfrac relax (lattice.boundary_xy = periodic) against LAMMPS (boundary
# p p f, fix box/relax x 0.0 y 0.0) on the identical network (make_data.py --periodic):
# energy and the relaxed periods L_x, L_y. Prints one line per quantity with the
# relative difference; exit 1 if any exceeds 1e-8.
# usage: bench/lammps/periodic.sh [NX=5 NY=4 NZ=6 CENTRE=3] [BUILD=build]
set -e
NX=${1:-5}; NY=${2:-4}; NZ=${3:-6}; C=${4:-3}; B=${5:-build}
here=$(cd "$(dirname "$0")" && pwd); root=$(cd "$here/../.." && pwd)
D=${TMPDIR:-/tmp}/dryfrac_lammps_periodic_${NX}_${NY}_${NZ}
mkdir -p "$D"
python3 "$here/make_data.py" "$NZ" "$D/data.lmp" --periodic "$NX" "$NY"
python3 "$here/make_data.py" "$NZ" "$D/c.in" --centre "$C"
python3 "$here/make_data.py" "$NZ" "$D/theta.tsv" --theta "$C"
(cd "$D" && OMP_NUM_THREADS=1 lmp -in "$here/in.relax_periodic" -var data data.lmp -var coeffs c.in -log log.lammps -screen none)
"$root/$B/dryfrac" relax -s lattice.N_x="$NX" -s lattice.N_y="$NY" -s lattice.N_z="$NZ" -s lattice.boundary_xy=periodic \
    -s elastic.tol_force=1e-12 --theta "$D/theta.tsv" -o "$D/dryfrac" --force > /dev/null
python3 - "$D" <<'PY'
import sys
d = sys.argv[1]
log = open(d + "/log.lammps").read().split("\n")
E = float([l for l in log if l.startswith("ENERGY")][-1].split()[1])
P = [float(v) for v in [l for l in log if l.startswith("PERIOD")][-1].split()[1:3]]
h, r = open(d + "/dryfrac/relax.tsv").read().split("\n")[:2]
row = dict(zip(h.split("\t"), r.split("\t")))
bad = 0
for name, a, b in (("energy", float(row["energy"]), E), ("period_x", float(row["period_x"]), P[0]),
                   ("period_y", float(row["period_y"]), P[1])):
    rel = abs(a - b) / abs(b)
    bad |= rel > 1e-8
    print("%-9s dryfrac %.17g  LAMMPS %.17g  rel. diff %.2e" % (name, a, b, rel))
sys.exit(1 if bad else 0)
PY
