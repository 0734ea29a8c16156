#!/bin/sh
# triage.sh FILE... — triage of fuzz_ckpt findings (raw checkpoint bytes) one by one:
#  1. the fuzz build on FILE alone (in-process read, DRYFRAC_CKPT_NO_FORK=1, the sanitizer
#     settings of run.sh): what the fault is, and its first frames outside the sanitizer
#     runtime, each with its module (libhdf5 or dryfrac's src/): a fault whose first
#     frames are all in libhdf5 is the library's (docs/fuzzing.md, "HDF5's own crashes");
#  2. the normal build: `dryfrac resume DIR` with FILE as DIR/checkpoint.h5 of the 2x2x2
#     run directory: must exit 2 with one line "dryfrac: error: ...", DIR untouched.
# One line per file, ending "ok" or "FAIL"; exit 1 if any fails. Details in $TRIAGE_LOG/.
# Environment: BUILD (default build), TRIAGE_VMEM_KB (ulimit -v for the resume; default
# 8000000: a shared machine; the library's runaway allocations then fail sooner).
set -u
BUILD=${BUILD:-build}
here=$(cd "$(dirname "$0")" && pwd)
data="$here/data/run2"
T=$(mktemp -d /tmp/dryfrac_triage.XXXXXX)
trap 'rm -rf "$T"' EXIT
logdir=${TRIAGE_LOG:-$BUILD/fuzz/triage}
mkdir -p "$logdir"
fail=0
for f in "$@"; do
    name=$(basename "$f")
    sum=$(sha1sum < "$f" | cut -c1-12)
    # 1. the fuzz build, in process
    flog="$logdir/$name.fuzz.log"
    mkdir -p "$T/fz"
    FUZZ_TMP="$T/fz" FUZZ_DATA="$here/data" OMP_NUM_THREADS=1 \
        LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0" ASAN_OPTIONS=allocator_may_return_null=1 \
        nice -n 19 "$BUILD/fuzz/fuzz_ckpt" -timeout=20 -rss_limit_mb=2048 -runs=1 "$f" > "$flog" 2>&1
    frc=$?
    kind=$(grep -o -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer): [a-zA-Z-]+|runtime error: .*|fuzz: .*' "$flog" | head -1 |
        sed 's/^ERROR: //')
    [ -n "$kind" ] || kind="no fault (exit $frc)"
    frames=$(grep -E '^ *#[0-9]+ 0x' "$flog" | grep -v -E 'libclang_rt|compiler-rt|sanitizer|/asan/|/ubsan/|fuzzer::|libFuzzer|__interceptor|___interceptor|__asan|__sanitizer|in malloc |in calloc |in realloc |in free |in mem(cpy|move|set)|in strlen |in strdup |in raise|in abort |in gsignal|libc\.so|__libc|sysdeps/' |
        head -4 | sed -E 's/^ *#[0-9]+ 0x[0-9a-f]+ in ([^ ]+) (.*)$/\1 \2/; s/^ *#[0-9]+ 0x[0-9a-f]+ +\((.*)\).*$/?? \1/' |
        sed -E 's|^([^ ]+) .*libhdf5[^ ]*.*|\1 [libhdf5]|; s|^([^ ]+) .*/(src/[^:]+):([0-9]+).*|\1 [\2:\3]|; s|^([^ ]+) .*/(tests/[^:]+):([0-9]+).*|\1 [\2:\3]|' |
        paste -sd ',' | sed 's/,/ < /g')
    [ -n "$frames" ] || frames="-"
    # where dryfrac's code is on that stack: its first frame (the caller into the library)
    via=$(grep -E '^ *#[0-9]+ 0x.* in [^ ]+ .*/src/[^ ]+:[0-9]+' "$flog" | head -1 |
        sed -E 's|^ *#([0-9]+) 0x[0-9a-f]+ in ([^ ]+) .*/(src/[^:]+:[0-9]+).*|#\1 \2 [\3]|')
    [ -n "$via" ] && frames="$frames; dryfrac's first frame: $via"
    # 2. the normal build
    d="$T/run_$sum"
    mkdir -p "$d"
    cp "$data/params.ini" "$data/cracks.tsv" "$data/depth_stats.tsv" "$data/front.tsv" "$d/"
    cp "$f" "$d/checkpoint.h5"
    before=$(cd "$d" && md5sum * | md5sum)
    t0=$(date +%s.%N)
    (ulimit -v "${TRIAGE_VMEM_KB:-8000000}"; exec nice -n 19 timeout 300 "$BUILD/dryfrac" resume "$d") > "$T/out" 2> "$T/err"
    rc=$?
    t1=$(date +%s.%N)
    after=$(cd "$d" && md5sum * | md5sum)
    cp "$T/err" "$logdir/$name.resume.err"
    nl=$(wc -l < "$T/err")
    verdict=ok
    [ $rc -eq 2 ] && [ "$nl" -eq 1 ] && grep -q '^dryfrac: error: ' "$T/err" && [ "$before" = "$after" ] || { verdict=FAIL; fail=1; }
    [ "$before" = "$after" ] && touched=untouched || touched=CHANGED
    printf '%s\t%s\t%s\t%s\tresume: exit %d, %d line(s), %.1f s, %s: %s\t%s\n' "$name" "$sum" "$kind" "$frames" $rc "$nl" \
        "$(echo "$t1 - $t0" | bc)" "$touched" "$(head -1 "$T/err" | sed "s|$d|DIR|g")" "$verdict"
    rm -rf "$d"
done
exit $fail
