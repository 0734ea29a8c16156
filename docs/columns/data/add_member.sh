#!/bin/sh
# add_member.sh — copy a finished member of the issue-14 ensemble into data/col14/.
#
#   DRYFRAC=build/dryfrac sh docs/columns/data/add_member.sh RUN_DIR
#
# RUN_DIR is a finished member run directory (of col14 itself or of a sub-ensemble
# run with the same command and fewer seeds or sweep values, e.g. col14d). Its sweep
# value and seed come from its params.ini; the member lands in
# col14/water.d_g=<value>/seed=<seed>/ without its checkpoint, cracks.tsv gzipped, and
# with the `dryfrac polygons --min-nodes 9` tables. Refused (exit 2, nothing copied):
# a run that has not reached t_end, parameters other than the ensemble's (checked by
# `dryfrac polygons col14 --finished` on a scratch copy), or a member already there.
set -eu
D=${DRYFRAC:-build/dryfrac}
[ $# -eq 1 ] || { echo "usage: add_member.sh RUN_DIR" >&2; exit 2; }
SRC=$1
HERE=$(cd "$(dirname "$0")" && pwd)
ENS=$HERE/col14
fail() { echo "add_member: $*" >&2; exit 2; }
[ -f "$SRC/params.ini" ] && [ -f "$SRC/cracks.tsv" ] && [ -f "$SRC/run_stats.tsv" ] ||
    fail "$SRC: not a finished run directory (params.ini, cracks.tsv, run_stats.tsv)"
key() { awk -F' = ' -v s="$2" -v k="$3" '/^\[/ { sec = substr($0, 2, length($0) - 2); next }
        sec == s && $1 == k { print $2 }' "$1"; }
dg=$(key "$SRC/params.ini" water d_g)
seed=$(key "$SRC/params.ini" run seed)
# the directory name as the ensemble writes it: the sweep value as given in ensemble.ini
val=$(awk -F' = ' '$1 == "sweep_values" { print $2 }' "$ENS/ensemble.ini" | tr ',' '\n' |
      awk -v d="$dg" '$1 + 0 == d + 0 { print $1 }')
[ -n "$val" ] || fail "d_g = $dg is not a sweep value of col14"
DST=$ENS/water.d_g=$val/seed=$seed
[ ! -e "$DST" ] || fail "$DST exists already"
W=$(mktemp -d "${TMPDIR:-/tmp}/add_member.XXXXXX")
trap 'rm -rf "$W"' EXIT
# a scratch copy of the ensemble with this member added: polygons --finished refuses a
# member whose parameters are not the ensemble's, and a run that has not finished
cp -r "$ENS" "$W/col14"
mkdir -p "$W/col14/water.d_g=$val/seed=$seed"
for f in params.ini cracks.tsv depth_stats.tsv front.tsv run_stats.tsv water_mass.tsv water_profiles.tsv; do
    cp "$SRC/$f" "$W/col14/water.d_g=$val/seed=$seed/"
done
for g in "$W"/col14/water.d_g=*/seed=*/cracks.tsv.gz; do [ -e "$g" ] && gunzip "$g"; done
"$D" polygons "$W/col14" --finished --min-nodes 9 > "$W/log" 2>&1 || { cat "$W/log" >&2; fail "polygons refused the member"; }
grep -q "water.d_g=$val/seed=$seed has not finished" "$W/log" && fail "$SRC has not finished"
M=$W/col14/water.d_g=$val/seed=$seed
mkdir -p "$DST"
for f in params.ini depth_stats.tsv front.tsv run_stats.tsv water_mass.tsv water_profiles.tsv polygons.tsv \
         polygon_sides.tsv cells.tsv junctions.tsv network_hist.tsv polygons_options.ini; do
    cp "$M/$f" "$DST/"
done
gzip -9 -n -c "$M/cracks.tsv" > "$DST/cracks.tsv.gz"
grep "members" "$W/log" | tail -n 1
echo "add_member: $DST"
