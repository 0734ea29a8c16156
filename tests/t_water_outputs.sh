#!/bin/sh
# t_water_outputs.sh — `dryfrac water` output files exactly as issue 2 names them:
# headers, one mass row per dt from t = 0, profiles every 10 h with one row per
# lattice node, columns consistent with each other; --sweep layout (one complete
# run directory per value + sweep.tsv) and sweep member = single run.
D=${DRYFRAC:-build/dryfrac}
W=$(mktemp -d "${TMPDIR:-/tmp}/dryfrac_twat.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 1
fail=0
err() { echo "FAIL: $*"; fail=$((fail+1)); }

"$D" water -o one >out.txt 2>err.txt || err "default run failed: $(cat err.txt)"
[ "$(head -1 one/water_mass.tsv)" = "$(printf 't_h\tmass_norm\tevap_kg_m2_s\tevap_ratio\th_top\tevaporated_kg_m2')" ] || err "water_mass.tsv header"
[ "$(head -1 one/water_profiles.tsv)" = "$(printf 't_h\tz_cm\ttheta_L\tpsi_m\th\tJ_L\tJ_V\tD_L\tk_L\tk_V')" ] || err "water_profiles.tsv header"
[ "$(wc -l < one/water_mass.tsv)" -eq 2002 ] || err "water_mass.tsv: $(wc -l < one/water_mass.tsv) lines, want 1 + 2001 (t = 0, 0.1, ..., 200 h)"
[ "$(wc -l < one/water_profiles.tsv)" -eq $((1 + 21 * 51)) ] || err "water_profiles.tsv: $(wc -l < one/water_profiles.tsv) lines, want 1 + 21 x 51"
[ -s one/params.ini ] || err "params.ini missing"
# every row has 6 / 10 tab-separated finite numbers; times are 0, 0.1, ... and 0, 10, ..., 200
awk -F'\t' 'NR > 1 { if (NF != 6) { print "mass row " NR ": " NF " fields"; bad = 1 }
                     for (i = 1; i <= NF; i++) if ($i !~ /^-?[0-9.]+(e[-+][0-9]+)?$/) { print "mass row " NR " field " i ": " $i; bad = 1 }
                     if (($1 - (NR - 2) * 0.1) > 1e-9 || ($1 - (NR - 2) * 0.1) < -1e-9) { print "mass row " NR ": t_h = " $1; bad = 1 } }
            END { exit bad }' one/water_mass.tsv || err "water_mass.tsv rows"
awk -F'\t' 'NR > 1 { if (NF != 10) { print "profile row " NR ": " NF " fields"; bad = 1 }
                     k = NR - 2; t = int(k / 51) * 10; z = (k % 51) * 0.05
                     if ($1 != t || ($2 - z) > 1e-9 || ($2 - z) < -1e-9) { print "profile row " NR ": t " $1 " z " $2; bad = 1 } }
            END { exit bad }' one/water_profiles.tsv || err "water_profiles.tsv rows"
# physics consistency of the columns: mass decreases, evap_ratio = E/E_p, the evaporated water equals the
# liquid lost (1 - mass_norm) rho_L theta_S L_z up to the vapour held in the pores (< rho_V0 theta_S L_z)
awk -F'\t' 'NR == 2 { if ($2 != 1 || $6 != 0) { print "t = 0 row: " $0; bad = 1 } }
            NR > 2 { if ($2 > prev + 1e-15) { print "mass increases at t = " $1; bad = 1 }
                     r = $3 / 2.7777777777777778e-05; if ((r - $4) > 1e-9 || (r - $4) < -1e-9) { print "evap_ratio at t = " $1; bad = 1 }
                     d = $6 - (1 - $2) * 12.5; if (d > 2.2e-4 || d < -2.2e-4) { print "budget columns at t = " $1 ": " d; bad = 1 } }
            { prev = $2 } END { exit bad }' one/water_mass.tsv || err "water_mass.tsv columns inconsistent"
# profile: J_L + J_V = -E at the top, 0 at the bottom; theta_L <= theta_S; h in (0, 1]
awk -F'\t' 'FNR == NR { if (FNR > 1) E[$1] = $3; next }
            FNR > 1 { if ($2 == 0) { s = $6 + $7 + E[$1]; if (s > 1e-15 || s < -1e-15) { print "top flux at t = " $1; bad = 1 } }
                      if ($2 == 2.5 && ($6 != 0 || $7 != 0)) { print "bottom flux at t = " $1; bad = 1 }
                      if ($3 > 0.5 + 1e-12 || $3 <= 0 || $5 <= 0 || $5 > 1) { print "range: " $0; bad = 1 } }
            END { exit bad }' one/water_mass.tsv one/water_profiles.tsv || err "water_profiles.tsv values"

# sweep: one complete run directory per value, named key=value, plus sweep.tsv
"$D" water -o sw --sweep water.d_g=0.100,0.050,0.030,0.010 >out.txt 2>err.txt || err "sweep failed: $(cat err.txt)"
printf 'key\tvalue\tsubdir\nwater.d_g\t0.100\twater.d_g=0.100\nwater.d_g\t0.050\twater.d_g=0.050\nwater.d_g\t0.030\twater.d_g=0.030\nwater.d_g\t0.010\twater.d_g=0.010\n' > want.tsv
cmp -s want.tsv sw/sweep.tsv || err "sweep.tsv: $(cat sw/sweep.tsv)"
for v in 0.100 0.050 0.030 0.010; do
    for f in params.ini water_mass.tsv water_profiles.tsv; do
        [ -s "sw/water.d_g=$v/$f" ] || err "sw/water.d_g=$v/$f missing"
    done
    awk -v v="$v" '$1 == "d_g" { found = ($3 == v + 0) } END { exit !found }' "sw/water.d_g=$v/params.ini" || err "d_g = $v not in its params.ini"
done
for f in water_mass.tsv water_profiles.tsv; do
    cmp -s one/$f "sw/water.d_g=0.050/$f" || err "sweep member d_g = 0.050 differs from the default run ($f)"
done
# larger particles lose more water by 200 h (paper, Fig. water_s)
last() { tail -1 "sw/water.d_g=$1/water_mass.tsv" | cut -f2; }
awk -v a="$(last 0.100)" -v b="$(last 0.050)" -v c="$(last 0.030)" -v d="$(last 0.010)" 'BEGIN { exit !(a < b && b < c && c < d) }' \
    || err "mass at 200 h not ordered by d_g: $(last 0.100) $(last 0.050) $(last 0.030) $(last 0.010)"
# profile_every_h and a t_end that is not a multiple of dt: last row at t_end
"$D" water -o odd -s time.t_end_h=1.05 -s water.profile_every_h=0.5 >/dev/null 2>err.txt || err "odd run: $(cat err.txt)"
[ "$(tail -1 odd/water_mass.tsv | cut -f1)" = "1.05" ] || err "last mass row not at t_end: $(tail -1 odd/water_mass.tsv | cut -f1)"
[ "$(cut -f1 odd/water_profiles.tsv | uniq | tr '\n' ' ')" = "t_h 0 0.5 1 " ] || err "profile times: $(cut -f1 odd/water_profiles.tsv | uniq | tr '\n' ' ')"
[ $fail -eq 0 ] && echo "t_water_outputs: ok"
[ $fail -eq 0 ]
