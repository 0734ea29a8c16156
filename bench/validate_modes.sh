#!/bin/sh
# validate_modes.sh — do two relaxation modes give statistically the same crack
# patterns? Runs one seed ensemble per mode (`dryfrac ensemble`, one thread per member)
# and compares them with `dryfrac compare` (per-metric z scores and a chi^2 test of the
# layer profile; exit 0 = no difference seen, 1 = the ensembles differ).
#
# usage: bench/validate_modes.sh DRYFRAC_BIN OUTDIR SIZE SEEDS MODE_A MODE_B [extra -s args...]
#   SIZE   N (an N^3 lattice of the default size L = 2.5 cm) or NXxNYxNZ (e.g. 16x16x50:
#          L_z stays as configured, L_x and L_y = N * L_z / N_z keep the lattice spacing)
#   SEEDS  as for dryfrac ensemble --seeds (1-7, 1,3,5)
#   MODE   RELAX[:KEY=VALUE...]: -s elastic.relax=RELAX and -s elastic.KEY=VALUE for each
#          KEY=VALUE (a KEY with a dot is taken as section.key), e.g. fast,
#          fast:tol_decision=0.03, exact, certified; `energy` is -s elastic.stop=energy
#          (the relax mode left at its default; energy:KEY=VALUE adds keys likewise)
#   extra  further arguments for both ensembles, e.g. -s time.t_end_h=150
# env: JOBS (members at a time, default 1).
# Writes OUTDIR/A and OUTDIR/B (ensembles; one already complete with the same arguments
# is reused, a partial one is continued), OUTDIR/A.args, OUTDIR/B.args (the arguments it
# was run with), OUTDIR/compare.tsv (the table, also on stdout) and OUTDIR/compare.err.
# Exit status: that of dryfrac compare, or of the first failing ensemble.
set -u
if [ $# -lt 6 ]; then
    sed -n '2,/^# Exit status/p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
fi
BIN=$1 OUT=$2 SIZE=$3 SEEDS=$4 MODE_A=$5 MODE_B=$6
shift 6
JOBS=${JOBS:-1}

die() { echo "validate_modes: $*" >&2; exit 2; }
[ -x "$BIN" ] || die "'$BIN' is not an executable"

# the -s arguments of a lattice size
size_args() {
    echo "$1" | grep -Eq '^[0-9]+(x[0-9]+x[0-9]+)?$' || return 1
    case $1 in
    *x*x*)
        nx=${1%%x*} rest=${1#*x}; ny=${rest%%x*} nz=${rest#*x}
        # L_z as configured by the extra arguments, else the default
        lz=2.5
        for a in $EXTRA; do case $a in lattice.L_z=*) lz=${a#lattice.L_z=} ;; esac; done
        lx=$(awk -v n="$nx" -v l="$lz" -v m="$nz" 'BEGIN {printf "%.17g", n * l / m}')
        ly=$(awk -v n="$ny" -v l="$lz" -v m="$nz" 'BEGIN {printf "%.17g", n * l / m}')
        echo "-s lattice.N_x=$nx -s lattice.N_y=$ny -s lattice.N_z=$nz -s lattice.L_x=$lx -s lattice.L_y=$ly" ;;
    *) echo "-s lattice.N_x=$1 -s lattice.N_y=$1 -s lattice.N_z=$1" ;;
    esac
}

# the -s arguments of a mode token
mode_args() {
    head=${1%%:*}
    case $head in
    '') return 1 ;;
    energy) printf '%s' "-s elastic.stop=energy" ;;
    *) printf '%s' "-s elastic.relax=$head" ;;
    esac
    case $1 in *:*) rest=${1#*:} ;; *) rest= ;; esac
    for kv in $(echo "$rest" | tr ':' ' '); do
        case $kv in *=*) ;; *) return 1 ;; esac
        case ${kv%%=*} in *.*) printf ' %s' "-s $kv" ;; *) printf ' %s' "-s elastic.$kv" ;; esac
    done
    echo
}

EXTRA="$*"
S=$(size_args "$SIZE") || die "SIZE '$SIZE': want N or NXxNYxNZ"
MA=$(mode_args "$MODE_A") || die "MODE_A '$MODE_A': want RELAX[:KEY=VALUE...] or energy"
MB=$(mode_args "$MODE_B") || die "MODE_B '$MODE_B': want RELAX[:KEY=VALUE...] or energy"
mkdir -p "$OUT" || die "cannot create '$OUT'"

# ensemble NAME MODE_ARGS: OUTDIR/NAME, reused when complete with the same arguments
ensemble() {
    d=$OUT/$1
    args="ensemble $S $2 -s run.threads=1 -s run.vtk_times= $EXTRA --seeds $SEEDS --jobs $JOBS"
    if [ -s "$d/ensemble_members.tsv" ] && [ -f "$OUT/$1.args" ] && [ "$(cat "$OUT/$1.args")" = "$args" ]; then
        echo "validate_modes: $d complete ($(($(wc -l < "$d/ensemble_members.tsv") - 1)) members), reused" >&2
        return 0
    fi
    echo "validate_modes: $BIN $args -o $d" >&2
    start=$(date +%s)
    # shellcheck disable=SC2086 # word splitting of the argument lists is intended
    "$BIN" $args -o "$d" >&2 || return $?
    printf '%s\n' "$args" > "$OUT/$1.args"
    echo "validate_modes: $d done in $(($(date +%s) - start)) s" >&2
}
ensemble A "$MA" || exit $?
ensemble B "$MB" || exit $?

"$BIN" compare "$OUT/A" "$OUT/B" > "$OUT/compare.tsv" 2> "$OUT/compare.err"
rc=$?
cat "$OUT/compare.tsv"
cat "$OUT/compare.err" >&2
echo "validate_modes: A = $MODE_A, B = $MODE_B, $SIZE, seeds $SEEDS: compare exit $rc ($OUT/compare.tsv)" >&2
exit $rc
