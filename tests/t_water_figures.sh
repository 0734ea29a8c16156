#!/bin/sh
# t_water_figures.sh — `dryfrac figures DIR` writes the seven water figures (PNG via
# gnuplot pngcairo, with their .gp scripts) for a single run and for a sweep
# directory; water_param.tsv holds the constitutive relations; a directory
# without output is refused with exit 2, and so is a damaged water_profiles.tsv.
D=${DRYFRAC:-build/dryfrac}
W=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_tfig.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 1
fail=0
err() { echo "FAIL: $*"; fail=$((fail+1)); }
FIGS="water_param water_s water_t water_p water_h water_j water_d"
is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] && [ "$(wc -c < "$1")" -gt 10000 ]; }

"$D" water -o one -s time.t_end_h=160 >/dev/null || err "water run"
"$D" figures one > out.txt 2>err.txt || err "figures one: $(cat err.txt)"
grep -q "^figures: 7 PNG file(s) in one/figures" out.txt || err "figures one: $(cat out.txt)"
for f in $FIGS; do
    is_png "one/figures/$f.png" || err "one/figures/$f.png missing or not a PNG"
    [ -s "one/figures/$f.gp" ] || err "one/figures/$f.gp missing"
done
# the figures use the runs' own files
grep -q "water_mass.tsv" one/figures/water_s.gp || err "water_s.gp does not plot water_mass.tsv"
grep -q "index" one/figures/water_j.gp && grep -q "J_L(50 h)" one/figures/water_j.gp && grep -q "J_V(150 h)" one/figures/water_j.gp \
    || err "water_j.gp lacks the 50/100/150 h curves"
# axis labels carry units
grep -q "z \[cm\]" one/figures/water_t.gp && grep -q "J kg^{-1}" one/figures/water_p.gp && grep -q "kg m^{-2} s^{-1}" one/figures/water_j.gp \
    && grep -q "kg m^{-1} s^{-1}" one/figures/water_d.gp && grep -q "t \[h\]" one/figures/water_s.gp || err "axis labels without units"
# water_param.tsv at theta_L = theta_S: k_L = k_L0 = 1e-3 psi_m0^-2, |psi_m| = 0.5 d_g^-1/2 (B: d_g = 0.05 mm)
tail -1 one/figures/water_param.tsv | awk -F'\t' '{ if ($1 != 0.5) exit 1
    kB = 1e-3 / (0.25 / 0.05); pB = 0.5 / sqrt(0.05); pD = 0.5 / sqrt(0.01)
    if ((($3 - kB) / kB)^2 > 1e-14 || (($7 - pB) / pB)^2 > 1e-14 || (($9 - pD) / pD)^2 > 1e-14) exit 1 }' \
    || err "water_param.tsv at theta_S: $(tail -1 one/figures/water_param.tsv)"

"$D" water -o sw --sweep water.d_g=0.100,0.050,0.030,0.010 -s time.t_end_h=160 >/dev/null || err "sweep"
"$D" figures sw > out.txt 2>err.txt || err "figures sw: $(cat err.txt)"
for f in $FIGS; do is_png "sw/figures/$f.png" || err "sw/figures/$f.png"; done
for L in "A: d_g = 0.100 mm" "B: d_g = 0.050 mm" "C: d_g = 0.030 mm" "D: d_g = 0.010 mm"; do
    grep -qF "$L" sw/figures/water_s.gp || err "water_s.gp lacks curve '$L'"
done
# figures again (re-plotting replaces the PNGs)
"$D" figures sw >/dev/null 2>&1 || err "figures twice"
# a directory without output
mkdir empty
"$D" figures empty >/dev/null 2>err.txt; rc=$?
[ $rc -eq 2 ] && grep -q "holds no dryfrac output" err.txt || err "empty dir: exit $rc $(cat err.txt)"
# a damaged water_profiles.tsv (a truncated row) is refused, file and line named
cp -r one dmg && rm -rf dmg/figures && printf '100\t0.5\n' >> dmg/water_profiles.tsv
"$D" figures dmg > /dev/null 2> err.txt; rc=$?
[ $rc -eq 2 ] && grep -q "water_profiles.tsv:$(wc -l < dmg/water_profiles.tsv): malformed row" err.txt ||
    err "damaged water_profiles.tsv: exit $rc $(cat err.txt)"
[ $fail -eq 0 ] && echo "t_water_figures: ok"
[ $fail -eq 0 ]
