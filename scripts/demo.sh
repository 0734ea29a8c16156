#!/bin/sh
# demo.sh — the README's first command: a small real coupled run (20^3 lattice,
# the paper's Table I parameters otherwise, 0 -> 200 h) and all its figures in out/demo.
set -e
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
BUILD=${1:-build}
# run.threads=1: on a loaded 2-core machine OpenMP barriers spin (6x slower with 2 threads, measured)
$BUILD/dryfrac run -s lattice.N_x=20 -s lattice.N_y=20 -s lattice.N_z=20 -s run.threads=1 -o out/demo --force
$BUILD/dryfrac figures out/demo
$BUILD/dryfrac polygons out/demo
echo "figures in out/demo/figures/"
