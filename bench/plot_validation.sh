#!/bin/sh
# plot_validation.sh — the mean final crack profile of several ensembles, overlaid with
# their standard errors (issue 13: the decision rules side by side): per ensemble the
# t_h = T rows of ENS/ensemble_depth.tsv (mean and s.e. of the cumulative broken springs
# per layer over the seeds), written as data beside the PNG with the gnuplot script.
# usage: bench/plot_validation.sh OUT.png TITLE T_H LABEL1 ENS1 [LABEL2 ENS2 ...]   (env XMAX: depth range [cm])
# ENS: an ensemble directory, or a directory of run directories (its members' depth_stats.tsv).
OUT=$1; TITLE=$2; T=$3; shift 3
[ -n "$OUT" ] && [ $# -ge 2 ] || { echo "usage: $0 OUT.png TITLE T_H LABEL ENS [LABEL ENS ...]"; exit 2; }
base=${OUT%.png}
plot=""
i=0
while [ $# -ge 2 ]; do
    i=$((i + 1))
    if [ -f "$2/ensemble_depth.tsv" ]; then
        awk -F'\t' -v T="$T" 'NR > 2 && $2 == T { printf "%s\t%s\t%s\n", $4, $6, $7 }' "$2/ensemble_depth.tsv" \
            > "$base.$i.tsv"
        n=$(awk -F'\t' 'NR > 2 && $2 == '"$T"' { print $5; exit }' "$2/ensemble_depth.tsv")
    else # a directory of run directories (as dryfrac compare takes): mean and s.e. here
        n=$(ls -d "$2"/*/ | wc -l)
        cat "$2"/*/depth_stats.tsv | awk -F'\t' -v T="$T" '$1 == T { z[$2] = $3; s[$2] += $4; q[$2] += $4 * $4; c[$2]++ }
            END { for (k = 0; k in c; k++) { m = s[k] / c[k]; v = c[k] > 1 ? (q[k] - c[k] * m * m) / (c[k] - 1) : 0;
                  printf "%s\t%.6g\t%.6g\n", z[k], m, sqrt(v > 0 ? v : 0) / sqrt(c[k]) } }' > "$base.$i.tsv"
    fi
    [ -s "$base.$i.tsv" ] || { echo "no rows at t_h = $T in $2"; exit 2; }
    # a quote inside a gnuplot string is doubled; an underscore is escaped (enhanced text)
    label=$(printf '%s' "$1" | sed "s/'/''/g; s/_/\\\\_/g")
    plot="$plot${plot:+, }'$(basename "$base").$i.tsv' using (\$1 + 0.004 * ($i - 1)):2:3 with yerrorlines lw 1.5 pt 7 ps 0.6 title '$label ($n seeds)'"
    shift 2
done
cat > "$base.gp" <<GP
set terminal pngcairo size 900,600 font ",11"
set output '$(basename "$OUT")'
set title "$TITLE"
set xlabel 'depth z [cm]'
set ylabel 'broken springs per layer at t = $T h (mean ± s.e.)'
set key top right
set grid
set xrange [0:${XMAX:-*}]
plot $plot
GP
(cd "$(dirname "$OUT")" && gnuplot "$(basename "$base").gp")
