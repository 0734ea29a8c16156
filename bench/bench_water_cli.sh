#!/bin/sh
# bench_water_cli.sh — wall time of the whole command for the paper's four-diameter
# sweep to 200 h (solver + all output files), median of N runs.
# usage: bench/bench_water_cli.sh [path/to/dryfrac] [N (default 7)]
D=${1:-build/dryfrac}
N=${2:-7}
W=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_bw.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
i=0
while [ $i -lt "$N" ]; do
    s=$(date +%s.%N)
    "$D" water -o "$W/sw" --force --sweep water.d_g=0.100,0.050,0.030,0.010 >/dev/null || exit 1
    e=$(date +%s.%N)
    awk -v a="$s" -v b="$e" 'BEGIN { printf "%.6f\n", b - a }'
    i=$((i+1))
done | sort -n | awk -v n="$N" '{ t[NR] = $1 } END { printf "dryfrac water --sweep A-D (200 h, 4 run dirs, %d mass rows + %d profile rows each): median %.3f s, min %.3f s, max %.3f s over %d runs\n", 2001, 21 * 51, t[int((n + 1) / 2)], t[1], t[n], n }'
