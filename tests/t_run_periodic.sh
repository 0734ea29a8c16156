#!/bin/sh
# t_run_periodic.sh — the coupled run on a laterally periodic lattice
# (lattice.boundary_xy = periodic, elastic.relax = exact; docs/periodic.md): springs
# across the seam break, no intact spring is over F_c at the snapshots, the cracks
# stay inside the periodic index ranges; SIGTERM + resume gives every output bit for
# bit (the periods are in the checkpoint, and in the stored geometry of the global
# solves' multigrid); 1 and 2
# threads agree; an ensemble of periodic members runs; the VTK snapshot
# reads back; polygons (cells wrap: none touches a side) and figures run on it;
# certified breaks the exact run's springs (windows wrap); fast (the default rule) runs on periodic lattices:
# 1 and 2 threads agree bit for bit, SIGTERM + resume gives the uninterrupted run's
# outputs, springs across the seam break, and no intact spring is over
# F_c (1 + tol_decision) at the snapshots.
set -u
D=${DRYFRAC:-build/dryfrac}
PY=/usr/bin/python3
T=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_trunper.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
fail=0

# max_intact DIR BOUND LABEL: at the snapshots t = 100 and 150 h no intact spring
# carries more than BOUND F_c
max_intact() {
    for t in 100 150; do
        awk -F'\t' 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i }
                    NR > 1 && $c["broken"] == 0 && $c["force_over_Fc"] > m { m = $c["force_over_Fc"] }
                    END { printf "  '"$3"'t = '$t' h: max intact force %.4f F_c\n", m; exit !(m <= '"$2"') }' "$1/springs_$t.tsv" \
            && ok "${3}t = $t h: no intact spring over $2 F_c" || bad "${3}t = $t h: a spring over $2 F_c"
    done
}

# interrupt_resume REF DIR N WAIT LABEL ARGS...: run ARGS into DIR, SIGTERM it once
# cracks.tsv has N lines (waiting at most WAIT tenths of a second), resume, and compare
# every output with the uninterrupted run REF
interrupt_resume() {
    ref=$1 dir=$2 half=$3 wmax=$4 lab=$5
    shift 5
    "$D" run "$@" -s run.threads=2 -s run.checkpoint_every_h=7 -o "$dir" > "$T/log" 2>&1 &
    pid=$!
    i=0
    while [ $i -lt "$wmax" ] && [ "$({ wc -l < "$dir/cracks.tsv"; } 2> /dev/null || echo 0)" -lt "$half" ]; do
        sleep 0.1
        i=$((i + 1))
    done
    kill -TERM $pid 2> /dev/null
    wait $pid
    rc=$?
    "$D" resume "$dir" > "$T/log2" 2>&1 || { bad "${lab}resume"; cat "$T/log2"; }
    same=1
    for f in cracks.tsv depth_stats.tsv front.tsv water_mass.tsv springs_100.tsv nodes_150.tsv lattice_150.vtu; do
        cmp -s "$ref/$f" "$dir/$f" || { same=0; echo "  $f differs"; }
    done
    [ $same = 1 ] && [ $rc -eq 6 ] && ok "${lab}SIGTERM (exit $rc) + resume: outputs bit for bit" ||
        bad "${lab}resume (first leg exit $rc)"
}
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }
P0="-s lattice.N_x=8 -s lattice.N_y=8 -s lattice.N_z=8 -s lattice.boundary_xy=periodic
    -s time.t_end_h=150 -s run.vtk_times=100,150 -s run.progress=off"
P="$P0 -s elastic.relax=exact"

"$D" run $P -s run.threads=2 -o "$T/a" > "$T/log" 2>&1 || { bad "periodic run"; cat "$T/log"; exit 1; }
n=$(($(wc -l < "$T/a/cracks.tsv") - 1))
awk -F'\t' 'NR > 1 { if ($3 < 0 || $3 > 7 || $4 < 0 || $4 > 7 || $5 < 0 || $5 > 8) bad = 1
                     if (($3 == 7 && $6 == 1) || ($4 == 7 && $7 == 1) || ($4 == 0 && $7 == -1)) seam++ }
            END { printf "  %d seam springs broken\n", seam; exit bad || seam == 0 }' "$T/a/cracks.tsv" \
    && ok "$n breaks, inside 0..7 x 0..7, springs across the seam among them" || bad "crack indices / no seam breaks"
max_intact "$T/a" 1 ""

# SIGTERM mid-run, resume: every output as the uninterrupted run's
interrupt_resume "$T/a" "$T/b" $((n / 2)) 200 "" $P
h5dump -d /arrays/periods "$T/b/checkpoint.h5" > /dev/null 2>&1 && ok "checkpoint holds arrays/periods" || bad "no periods in the checkpoint"
# the current-Hessian multigrid (the run switches to it at 73.5 h): its stored geometry
# holds the periods after the positions, 3n + 2 = 3 * 8 * 8 * 9 + 2 values
h5dump -H -d /arrays/precond_positions "$T/b/checkpoint.h5" 2> /dev/null | grep -q 'SIMPLE { ( 1730 )' \
    && ok "checkpoint holds the multigrid geometry with the periods (1730 values)" || bad "arrays/precond_positions"

"$D" run $P -s run.threads=1 -o "$T/c" > "$T/log" 2>&1 && cmp -s "$T/a/cracks.tsv" "$T/c/cracks.tsv" \
    && ok "1 and 2 threads: the same cracks.tsv" || bad "thread count changes the run"

if $PY -c 'import meshio' 2> /dev/null; then
    $PY - "$T/a/lattice_150.vtu" <<'PY' && ok "lattice_150.vtu read back: 8 x 8 x 9 points" || bad "VTK snapshot"
import sys, meshio
m = meshio.read(sys.argv[1])
assert m.points.shape == (8 * 8 * 9, 3), m.points.shape
assert m.cell_data['broken'][0].sum() > 0
PY
else
    bad "meshio not importable by $PY (setup.sh installs python3-meshio): VTK snapshot not read back"
fi

"$D" polygons "$T/a" > "$T/log" 2>&1 &&
    awk -F'\t' 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } NR > 1 { n++; s += $c["touches_side"] }
                END { printf "  %d cells\n", n; exit !(n > 0 && s == 0) }' "$T/a/cells.tsv" \
    && ok "polygons: cells wrap (none touches a side)" || { bad "polygons"; cat "$T/log"; }
"$D" figures "$T/a" > "$T/log" 2>&1 && [ -s "$T/a/figures/crack_t.png" ] && ok "figures" || { bad "figures"; cat "$T/log"; }

# an ensemble of periodic members (one job each)
"$D" ensemble -s lattice.N_x=6 -s lattice.N_y=6 -s lattice.N_z=6 -s lattice.boundary_xy=periodic -s elastic.relax=exact \
    -s time.t_end_h=150 -s run.progress=off --seeds 1-2 --jobs 2 -o "$T/ens" > "$T/log" 2>&1 &&
    [ -s "$T/ens/ensemble_depth.tsv" ] && ok "ensemble of 2 periodic members" || { bad "periodic ensemble"; tail -3 "$T/log"; }

# certified: its windows wrap across the seam (lattice_window.c) and are accepted when
# the residual is below the decision gap or tol_force: the exact run's springs, the same
# set; near-ties closer than tol_force may swap their order or step (at 8^3 two do).
# tests/test_periodic_cascade.c verifies every decision of a certified cascade.
"$D" run $P0 -s elastic.relax=certified -o "$T/cert" > "$T/log" 2>&1 &&
    [ "$(cut -f3-8 "$T/a/cracks.tsv" | sort)" = "$(cut -f3-8 "$T/cert/cracks.tsv" | sort)" ] &&
    [ "$(awk -F'\t' '$1 == "relax_box" { print $2 }' "$T/cert/run_stats.tsv")" -gt 100 ] \
    && ok "relax = certified: the exact run's broken springs, with wrapped window solves" || bad "certified differs from exact"

# fast on periodic lattices (docs/periodic.md): 12 x 12 x 8, windows off the seam exist
PF="-s lattice.N_x=12 -s lattice.N_y=12 -s lattice.N_z=8 -s lattice.boundary_xy=periodic -s elastic.relax=fast
    -s time.t_end_h=150 -s run.vtk_times=100,150 -s run.progress=off"
"$D" run $PF -s run.threads=2 -o "$T/fa" > "$T/log" 2>&1 || { bad "fast periodic run"; cat "$T/log"; exit 1; }
nf=$(($(wc -l < "$T/fa/cracks.tsv") - 1))
awk -F'\t' 'NR > 1 { if (($3 == 11 && $6 == 1) || ($4 == 11 && $7 == 1) || ($4 == 0 && $7 == -1)) seam++ }
            END { printf "  %d seam springs broken\n", seam; exit seam == 0 }' "$T/fa/cracks.tsv" \
    && ok "relax = fast: $nf breaks, springs across the seam among them" || bad "fast: no seam breaks"
max_intact "$T/fa" 1.01 "fast, "   # F_c (1 + tol_decision)
"$D" run $PF -s run.threads=1 -o "$T/fc" > "$T/log" 2>&1 && cmp -s "$T/fa/cracks.tsv" "$T/fc/cracks.tsv" \
    && ok "fast: 1 and 2 threads give the same cracks.tsv" || bad "fast: thread count changes the run"
interrupt_resume "$T/fa" "$T/fb" $((nf / 2)) 300 "fast: " $PF
exit $fail
