#!/bin/sh
# compare.sh -- issue-3 benchmark, dryfrac vs LAMMPS on the identical network:
# 50^3 lattice, theta(Z) = 0.05 + 0.45/(1+exp(-(Z-8)/1.5)), max per-node |F| <= 1e-6,
# (a) from the undeformed lattice, (b) warm after moving the centre 8 -> 8.1.
# Runs LAMMPS (serial, and mpirun -np 2) and bench_relax (1 and 2 threads)
# one after another on the same machine. usage: bench/lammps/compare.sh [N=50] [BUILD=build]
# DRYFRAC_WAIT (default passive) is dryfrac's OMP_WAIT_POLICY; "active" spins at
# barriers like MPI's busy polling (~8 % faster on a quiet machine, 2026-12-15).
set -e
N=${1:-50}; B=${2:-build}
here=$(cd "$(dirname "$0")" && pwd); root=$(cd "$here/../.." && pwd)
D=${TMPDIR:-/tmp}/dryfrac_lammps_$N
mkdir -p "$D"
[ -f "$D/data.lmp" ] || python3 "$here/make_data.py" "$N" "$D/data.lmp"
python3 "$here/make_data.py" "$N" "$D/c1.in" --centre 8
python3 "$here/make_data.py" "$N" "$D/c2.in" --centre 8.1
echo "machine: $(uname -m), $(lscpu | grep 'Model name' | sed 's/.*: *//'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
for np in 1 2; do
    cd "$D"
    if [ "$np" -gt 1 ]; then L="mpirun --allow-run-as-root --oversubscribe -np $np lmp"; else L="lmp"; fi
    OMP_NUM_THREADS=1 $L -in "$here/in.relax" -var data data.lmp -var coeffs1 c1.in -var coeffs2 c2.in -log log$np.lammps -screen none
    echo "LAMMPS np=$np:"
    grep -E "^Loop time|Iterations, force|ENERGY" log$np.lammps | sed 's/^/  /'
    cd "$root"
    echo "dryfrac threads=$np:"
    OMP_WAIT_POLICY=${DRYFRAC_WAIT:-passive} "$B/bench/bench_relax" "$N" fast 1e-6 "$np" | sed 's/^/  /'
done
echo "dryfrac plain PR-CG, threads=2:"
OMP_WAIT_POLICY=passive "$B/bench/bench_relax" "$N" cg 1e-6 2 | sed 's/^/  /'
