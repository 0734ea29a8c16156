#!/bin/sh
# ens_report.sh — the tables of docs/figures-50-ensemble/README.md from an ensemble
# directory's own TSVs (`dryfrac ensemble` + `dryfrac polygons ENSDIR`): breaks per member,
# the crack_d exponent (peak to 10 %), alpha by fit range and over the plateau of the local
# slope, and the columns per cross-section with the column size sqrt(L_x L_y / cells).
# usage: bench/ens_report.sh ENSDIR
D=${1:?usage: bench/ens_report.sh ENSDIR}
for f in ensemble_members.tsv ensemble_fit.tsv ensemble_alpha.tsv ensemble_cells.tsv params.ini; do
    [ -s "$D/$f" ] || { echo "ens_report: $D/$f missing" >&2; exit 2; }
done
LX=$(awk -F' = ' '$1 == "L_x" { print $2 }' "$D/params.ini")
LY=$(awk -F' = ' '$1 == "L_y" { print $2 }' "$D/params.ini")

echo "### Breaks per member (mean ± s.e. over seeds)"
echo
echo "| d_g [mm] | members | breaks | min – max |"
echo "| --- | --- | --- | --- |"
awk -F'\t' 'NR > 1 { v = $2; n[v]++; s[v] += $5; q[v] += $5 * $5
                    if (!(v in lo) || $5 < lo[v]) lo[v] = $5; if (!(v in hi) || $5 > hi[v]) hi[v] = $5
                    if (!(v in ord)) { ord[v] = ++k; key[k] = v } }
    END { for (i = 1; i <= k; i++) { v = key[i]; m = s[v] / n[v]
              se = n[v] > 1 ? sqrt((q[v] - n[v] * m * m) / (n[v] - 1) / n[v]) : 0
              printf "| %s | %d | %.0f ± %.0f | %d – %d |\n", v, n[v], m, se, lo[v], hi[v] } }' "$D/ensemble_members.tsv"
echo
echo "### The exponent of Fig. crack_d (least squares on the mean profile, peak to 10 % of it)"
echo
echo "| d_g [mm] | α ± fit s.e. | z range [cm] | layers |"
echo "| --- | --- | --- | --- |"
awk -F'\t' '$1 !~ /^#/ && $1 != "sweep_value" { printf "| %s | %.2f ± %.2f | %s – %s | %d |\n", $1, $3, $4, $6, $7, $8 }' \
    "$D/ensemble_fit.tsv"
echo
echo "### α per member over fixed ranges and over the plateau of the local slope (mean ± s.e. over seeds)"
echo
awk -F'\t' '$1 !~ /^#/ && $1 != "sweep_value" {
        r = ($2 == "plateau") ? "plateau " $3 "–" $4 : $3 "–" $4
        if (!(r in rs)) { rs[r] = 1; if ($2 != "plateau") rk[++nr] = r }
        if (!($1 in vs)) { vs[$1] = 1; vk[++nv] = $1 }
        a[$1, r] = ($6 == "nan") ? "—" : sprintf("%.2f ± %.2f", $6, $7)
        if ($2 == "plateau") p[$1] = ($6 == "nan") ? "none" : sprintf("%.2f ± %.2f (%s–%s cm)", $6, $7, $3, $4) }
    END { printf "| d_g [mm] |"; for (j = 1; j <= nr; j++) printf " %s cm |", rk[j]; printf " plateau |\n|---|"
          for (j = 0; j <= nr; j++) printf "---|"; printf "\n"
          for (i = 1; i <= nv; i++) { printf "| %s |", vk[i]; for (j = 1; j <= nr; j++) printf " %s |", a[vk[i], rk[j]]
                                      printf " %s |\n", p[vk[i]] } }' "$D/ensemble_alpha.tsv"
echo
echo "### Columns per cross-section at t_end (mean ± s.e. over seeds; size = sqrt($LX × $LY cm² / cells))"
echo
awk -F'\t' -v LX="$LX" -v LY="$LY" '$1 !~ /^#/ && $1 != "sweep_value" {
        if (!($2 in zs)) { zs[$2] = 1; zk[++nz] = $2 }
        if (!($1 in vs)) { vs[$1] = 1; vk[++nv] = $1 }
        c[$1, $2] = ($5 > 0) ? sprintf("%.0f ± %.0f (%.2f cm)", $5, $6, sqrt(LX * LY / $5)) : "0" }
    END { printf "| d_g [mm] |"; for (j = 1; j <= nz; j++) printf " z = %s cm |", zk[j]; printf "\n|---|"
          for (j = 1; j <= nz; j++) printf "---|"; printf "\n"
          for (i = 1; i <= nv; i++) { printf "| %s |", vk[i]; for (j = 1; j <= nz; j++) printf " %s |", c[vk[i], zk[j]]
                                      printf "\n" } }' "$D/ensemble_cells.tsv"
