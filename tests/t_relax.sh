#!/bin/sh
# t_relax.sh — `dryfrac relax`: outputs (relax.tsv columns, a well-formed VTK
# file (read back in t_vtk.sh), params.ini that loads back), free shrinkage under a
# uniform theta, and every bad --theta case (exit 2, message, nothing written).
set -u
D=${DRYFRAC:-build/dryfrac}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
S="-s lattice.N_x=6 -s lattice.N_y=5 -s lattice.N_z=7"
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }

theta() { # $1 = file, $2 = awk expression of Z
    printf 'Z\ttheta_L\n' > "$1"
    awk -v n=7 "BEGIN{for(z=0;z<=n;z++) printf \"%d\t%.12g\n\", z, $2}" >> "$1"
}
theta "$T/sig.tsv" '0.05+0.45/(1+exp(-(z-2)/1.5))'
"$D" relax $S --theta "$T/sig.tsv" -o "$T/out" > "$T/log" 2>&1 && ok "relax runs" || { bad "relax failed"; cat "$T/log"; }
head -1 "$T/out/relax.tsv" | grep -qx "$(printf 'energy\tmax_residual\titerations\tgradient_evals\tseconds\tsprings_over_Fc_tension\tmax_tension\tmax_compression\tperiod_x\tperiod_y')" \
    && ok "relax.tsv header" || bad "relax.tsv header"
[ "$(wc -l < "$T/out/relax.tsv")" -eq 2 ] && ok "one data row" || bad "rows"
awk -F'\t' 'NR==2 && $1 > 0 && $2 <= 1e-6 && $3 > 0 && $7 > 0 && $8 > 0 {f=1} END{exit !f}' "$T/out/relax.tsv" \
    && ok "energy > 0, residual <= 1e-6" || { bad "values"; cat "$T/out/relax.tsv"; }
[ -f "$T/out/params.ini" ] && "$D" relax -c "$T/out/params.ini" --theta "$T/sig.tsv" -o "$T/out2" > /dev/null 2>&1 \
    && cmp -s "$T/out/params.ini" "$T/out2/params.ini" && ok "params.ini loads back" || bad "params.ini round trip"
# lattice.vtu is binary (appended raw): tests/t_vtk.sh reads it back with meshio
head -c 300 "$T/out/lattice.vtu" | grep -q '<VTKFile type="UnstructuredGrid" version="1.0"' && ok "VTK header" || bad "VTK header"
# free shrinkage: uniform theta -> zero energy and force
theta "$T/uni.tsv" '0.3'
"$D" relax $S -s elastic.tol_force=1e-12 --theta "$T/uni.tsv" -o "$T/uni" > /dev/null 2>&1 \
    && awk -F'\t' 'NR==2 && $1 < 1e-20 && $2 <= 1e-12 && $6 == 0 {f=1} END{exit !f}' "$T/uni/relax.tsv" \
    && ok "uniform theta: free shrinkage" || bad "uniform theta"
# refuses to overwrite
"$D" relax $S --theta "$T/sig.tsv" -o "$T/out" > /dev/null 2>&1; [ $? -eq 2 ] && ok "no overwrite without --force" || bad "overwrite"
"$D" relax $S --theta "$T/sig.tsv" -o "$T/out" --force > /dev/null 2>&1 && ok "--force" || bad "--force"

badcase() { # $1 = name, $2 = file, $3 = message pattern
    rm -rf "$T/b"
    "$D" relax $S --theta "$2" -o "$T/b" > "$T/blog" 2>&1
    rc=$?
    if [ $rc -eq 2 ] && [ ! -e "$T/b" ] && grep -q "$3" "$T/blog"; then ok "bad: $1"; else bad "bad: $1 (rc $rc)"; cat "$T/blog"; fi
}
head -n 8 "$T/sig.tsv" > "$T/miss.tsv"; badcase "missing row" "$T/miss.tsv" "Z = 7 missing"
{ cat "$T/sig.tsv"; printf '3\t0.2\n'; } > "$T/dup.tsv"; badcase "duplicate Z" "$T/dup.tsv" "given twice"
{ cat "$T/sig.tsv"; printf '8\t0.2\n'; } > "$T/extra.tsv"; badcase "Z beyond N_z" "$T/extra.tsv" "extra.tsv:10:1: column .Z.: expected an integer in \[0, 7\], got .8."
sed 's/^4\t.*/4\t0.6/' "$T/sig.tsv" > "$T/big.tsv"; badcase "theta > theta_S" "$T/big.tsv" "outside \[0, theta_S"
sed 's/^4\t.*/4\t-0.1/' "$T/sig.tsv" > "$T/neg.tsv"; badcase "theta < 0" "$T/neg.tsv" "outside"
sed 's/^4\t.*/4\tnan/' "$T/sig.tsv" > "$T/nan.tsv"; badcase "nan" "$T/nan.tsv" "nan.tsv:6:2: column .theta_L.: expected one finite number, got .nan."
sed 's/^4\t.*/4\t0.2 0.3/' "$T/sig.tsv" > "$T/two.tsv"; badcase "two numbers" "$T/two.tsv" "two.tsv:6: malformed row: 3 fields, expected 2"
sed '1s/.*/z\ttheta/' "$T/sig.tsv" > "$T/hdr.tsv"; badcase "header" "$T/hdr.tsv" "header"
: > "$T/empty.tsv"; badcase "empty" "$T/empty.tsv" "empty"
badcase "no file" "$T/nope.tsv" "cannot open"
rm -rf "$T/b"; "$D" relax $S -o "$T/b" > "$T/blog" 2>&1; [ $? -eq 2 ] && [ ! -e "$T/b" ] && ok "missing --theta" || bad "missing --theta"
exit $fail
