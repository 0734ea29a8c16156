#!/bin/sh
# run.sh -- build the LAMMPS input for the issue-3 benchmark and time LAMMPS.
# usage: bench/lammps/run.sh [N=50] [NP=1]   (NP > 1 runs mpirun -np NP lmp)
set -e
N=${1:-50}; NP=${2:-1}
D=${TMPDIR:-/tmp}/dryfrac_lammps_$N
mkdir -p "$D"
here=$(cd "$(dirname "$0")" && pwd)
python3 "$here/make_data.py" "$N" "$D/data.lmp"
python3 "$here/make_data.py" "$N" "$D/c1.in" --centre 8
python3 "$here/make_data.py" "$N" "$D/c2.in" --centre 8.1
cd "$D"
if [ "$NP" -gt 1 ]; then L="mpirun --allow-run-as-root -np $NP lmp"; else L="lmp"; fi
OMP_NUM_THREADS=1 $L -in "$here/in.relax" -var data data.lmp -var coeffs1 c1.in -var coeffs2 c2.in -log log.lammps -screen none
grep -E "Loop time|Minimization stats|Stopping criterion|Energy initial|Force max|Iterations, force|ENERGY" log.lammps
