#!/bin/sh
# t_cli_bad_input.sh — every bad-input case of issue 2: exit status 2, one line
# "dryfrac: error: ..." naming the key/value/what is allowed, and nothing written.
# Also: a failure after the output directory was created leaves no directory.
D=${DRYFRAC:-build/dryfrac}
W=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_tcli.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 1
fail=0; n=0

# bad CMD... -- expect exit 2, stderr one line containing PATTERN, no ./out
bad() {
    pat=$1; shift
    n=$((n+1))
    rm -rf out
    "$D" "$@" >stdout 2>stderr
    rc=$?
    lines=$(wc -l < stderr)
    if [ "$rc" -ne 2 ]; then echo "FAIL [$*]: exit $rc, want 2"; fail=$((fail+1)); return; fi
    if [ "$lines" -ne 1 ] || ! grep -q "^dryfrac: error: " stderr; then echo "FAIL [$*]: stderr not one error line:"; cat stderr; fail=$((fail+1)); return; fi
    if ! grep -qF -- "$pat" stderr; then echo "FAIL [$*]: message lacks '$pat': $(cat stderr)"; fail=$((fail+1)); return; fi
    if [ -e out ]; then echo "FAIL [$*]: output directory was created"; fail=$((fail+1)); return; fi
    if [ -s stdout ]; then echo "FAIL [$*]: wrote to stdout"; fail=$((fail+1)); return; fi
}

S="-s time.t_end_h=1"
# unknown section / key (override and config file)
bad "unknown section [nope]"            water -o out -s nope.x=1
bad "unknown key 'nope' in section [water]" water -o out -s water.nope=1
printf '[nope]\nx = 1\n' > sec.ini;       bad "unknown section [nope]" water -o out -c sec.ini
printf '[water]\nnope = 1\n' > key.ini;   bad "unknown key 'nope'" water -o out -c key.ini
# a key given twice
printf '[water]\nd_g = 0.1\nd_g = 0.2\n' > twice.ini;  bad "water.d_g given twice" water -o out -c twice.ini
printf '[water]\nd_g = 0.1\n[time]\ndt_h = 1\n[water]\nd_g = 0.2\n' > twice2.ini; bad "water.d_g given twice" water -o out -c twice2.ini
bad "water.d_g given twice"             water -o out -s water.d_g=0.1 -s water.d_g=0.2
# not one finite number
for v in abc "" "1 2" nan inf -inf 1e999 0.1x "1,2"; do
    bad "water.d_g = '$v': not one finite number" water -o out -s "water.d_g=$v"
done
printf '[water]\nT = 293 K\n' > num.ini;  bad "water.T = '293 K': not one finite number" water -o out -c num.ini
# out-of-range physics
bad "water.theta_S = 0 is out of range: must be in (0, 1)"   water -o out -s water.theta_S=0
bad "water.theta_S = 1 is out of range: must be in (0, 1)"   water -o out -s water.theta_S=1
bad "water.theta_S = 1.5 is out of range"                    water -o out -s water.theta_S=1.5
bad "water.h_a = 1 is out of range: must be in [0, 1)"       water -o out -s water.h_a=1
bad "water.h_a = -0.1 is out of range: must be in [0, 1)"    water -o out -s water.h_a=-0.1
for k in water.d_g water.E_p water.T lattice.L_x lattice.L_y lattice.L_z time.dt_h water.rho_L water.D_V; do
    bad "$k = 0 is out of range: must be > 0"  water -o out -s "$k=0"
    bad "$k = -1 is out of range: must be > 0" water -o out -s "$k=-1"
done
bad "time.t_end_h = -1 is out of range: must be >= 0"        water -o out -s time.t_end_h=-1
# a lateral size that does not match N a0 (a0 = L_z / N_z): refused, in either order
bad "lattice.L_x = 2.5 cm does not match N_x a0 = 40 x 0.125 = 5 cm" run -o out -s lattice.N_x=40 -s lattice.N_z=20 -s lattice.L_x=2.5 $S
bad "lattice.L_y = 2.5 cm does not match N_y a0 = 40 x 0.125 = 5 cm" run -o out -s lattice.L_y=2.5 -s lattice.N_y=40 -s lattice.N_z=20 $S
printf '[lattice]\nN_x = 8\nL_x = 1\n' > lat.ini; bad "lattice.L_x = 1 cm does not match N_x a0 = 8 x 0.05 = 0.4 cm" run -o out -c lat.ini $S
for k in N_x N_y N_z; do
    for v in 1 0 -5 2.5 abc 1e3x; do
        bad "lattice.$k = '$v': must be an integer in [2, 1000]" water -o out -s "lattice.$k=$v"
    done
done
bad "water.refine = '0': must be an integer in [1, 64]"      water -o out -s water.refine=0
# missing or malformed config file
bad "config file 'missing.ini': cannot open"                 water -o out -c missing.ini
mkdir adir.ini;                                  bad "config file 'adir.ini': cannot read" water -o out -c adir.ini
printf '[water\nd_g = 0.1\n' > m1.ini;           bad "m1.ini:1: malformed section header" water -o out -c m1.ini
printf '[]\n' > m2.ini;                          bad "m2.ini:1: malformed section header" water -o out -c m2.ini
printf '[water]\nd_g 0.1\n' > m3.ini;            bad "m3.ini:2: expected 'key = value'" water -o out -c m3.ini
printf 'd_g = 0.1\n' > m4.ini;                   bad "m4.ini:1: key outside any [section]" water -o out -c m4.ini
bad "missing value after -c"                                 water -o out -c
bad "override 'water.d_g': expected section.key=value"       water -o out -s water.d_g
# unknown command or flag, stray arguments, missing -o
bad "unknown command 'bogus'"                                bogus -o out
bad "unknown option '--bogus'"                               water -o out --bogus
bad "unknown option '--theta'"                               water -o out --theta x.tsv
bad "unexpected argument 'extra'"                            water -o out extra
bad "missing -o DIR"                                         water
bad "missing value after -o"                                 water -o
# --sweep
bad "--sweep value 2: water.d_g = -1 is out of range"        water -o out --sweep water.d_g=0.1,-1
bad "--sweep value 1: water.d_g = 'x': not one finite"       water -o out --sweep water.d_g=x
bad "empty value in the list"                                water -o out --sweep water.d_g=0.1,,0.2
bad "empty value in the list"                                water -o out --sweep water.d_g=0.1,
bad "value '0.1' given twice"                                water -o out --sweep water.d_g=0.1,0.1
bad "unknown key 'nope'"                                     water -o out --sweep water.nope=1
bad "expected section.key=V1,V2"                             water -o out --sweep d_g=1
# figures: not a directory
bad "figures: 'out' is not a directory"                      figures out
bad "missing DIR"                                            figures

# an output directory that already holds results: refused, untouched
n=$((n+1))
mkdir res && echo keep > res/old.tsv
"$D" water -o res $S >stdout 2>stderr; rc=$?
if [ $rc -ne 2 ] || ! grep -q "already holds results; use --force" stderr || [ "$(ls res)" != "old.tsv" ] || [ "$(cat res/old.tsv)" != keep ]; then
    echo "FAIL: non-empty output dir: exit $rc, $(cat stderr), contents $(ls res)"; fail=$((fail+1)); fi
n=$((n+1))
"$D" water -o res --sweep water.d_g=0.1,0.05 $S >stdout 2>stderr; rc=$?
if [ $rc -ne 2 ] || [ "$(ls res)" != "old.tsv" ]; then echo "FAIL: non-empty sweep dir: exit $rc"; fail=$((fail+1)); fi
# an output path that is a file
n=$((n+1))
echo x > afile
"$D" water -o afile $S >stdout 2>stderr; rc=$?
if [ $rc -ne 2 ] || ! grep -q "exists and is not a directory" stderr || [ "$(cat afile)" != x ]; then
    echo "FAIL: output is a file: exit $rc $(cat stderr)"; fail=$((fail+1)); fi
# --force replaces the results
n=$((n+1))
"$D" water -o res --force $S >stdout 2>stderr; rc=$?
if [ $rc -ne 0 ] || [ -e res/old.tsv ] || [ ! -s res/water_mass.tsv ]; then echo "FAIL: --force: exit $rc $(cat stderr)"; fail=$((fail+1)); fi

# a failure after the directory was created (file-size limit: writes fail with EFBIG)
# leaves no partial output directory, for a single run and for a sweep
for args in "" "--sweep water.d_g=0.1,0.05"; do
    n=$((n+1))
    rm -rf out
    sh -c "trap '' XFSZ; ulimit -f 8; exec \"$D\" water -o out $args" >stdout 2>stderr; rc=$?
    if [ $rc -ne 3 ] || [ -e out ] || ! grep -q "^dryfrac: error: .*write" stderr; then
        echo "FAIL: write failure [$args]: exit $rc, out exists: $([ -e out ] && echo yes || echo no), $(cat stderr)"; fail=$((fail+1)); fi
done
# ... and a pre-existing empty directory is left empty, not removed
n=$((n+1))
rm -rf out && mkdir out
sh -c "trap '' XFSZ; ulimit -f 8; exec \"$D\" water -o out" >stdout 2>stderr; rc=$?
if [ $rc -ne 3 ] || [ ! -d out ] || [ -n "$(ls out)" ]; then echo "FAIL: write failure into empty dir: exit $rc, $(ls out 2>&1)"; fail=$((fail+1)); fi

echo "t_cli_bad_input: $((n-fail))/$n cases ok"
[ $fail -eq 0 ]
