#!/bin/sh
# run_all.sh — runs every C test binary (build/tests/test_*) and every shell test
# (tests/t_*.sh); fails if any fails. Shell tests get DRYFRAC=path/to/binary.
BUILD=${BUILD:-build}
case "$BUILD" in
    /*) DF_BUILD="$BUILD" ;;
    *) DF_BUILD="$(cd "$(dirname "$0")/.." && pwd)/$BUILD" ;;
esac
export DF_BUILD
export DRYFRAC="$DF_BUILD/dryfrac"
# Spinning OpenMP threads starve each other on a shared or loaded machine (one test went
# from 13 s to 387 s); passive waiting changes no result (reductions have a fixed order).
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
fail=0; n=0
for t in "$BUILD"/tests/test_* "$(dirname "$0")"/t_*.sh; do
    [ -x "$t" ] || continue
    n=$((n+1))
    start=$(date +%s)
    if "$t" > "/tmp/dryfrac_test_$$.log" 2>&1; then
        echo "PASS $(basename "$t") ($(( $(date +%s) - start ))s)"
    else
        echo "FAIL $(basename "$t")"; sed 's/^/    /' "/tmp/dryfrac_test_$$.log" | tail -40
        fail=$((fail+1))
    fi
done
rm -f "/tmp/dryfrac_test_$$.log"
echo "$((n-fail))/$n tests passed"
[ "$fail" -eq 0 ]
