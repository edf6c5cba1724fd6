#!/usr/bin/env bash
# On a machine with a GPU: build tcvt (release), then run `tcvt info`, `tcvt validate
# --points 10000`, `tcvt bench --json`, the small-batch crossover (`tcvt info --crossover`),
# and the built-in default sweep on both backends (timed), and write everything into ONE
# JSON file.
#
#   scripts/gpu-check.sh [OUT.json]            # default gpu-check.json
#
# Environment:
#   TCVT_BIN=path    use this binary instead of building one (skips `cargo build --release`)
#   KEEP=1           keep the scratch folder (sweep outputs, raw logs); its path is printed
#   SWEEP_BACKENDS   backends of the timed sweep (default "cpu gpu")
#
# The GPU steps use `--backend gpu` (any adapter, lavapipe included), so the script also
# runs, slowly, where the only adapter is a software one; `info.auto_backend` in the JSON
# says what `--backend auto` would have taken. Every step runs even when an earlier one
# failed; the JSON records each exit code, and the script exits non-zero when any did.
# Needs bash, coreutils and cargo; no jq, no python.
set -uo pipefail
cd "$(dirname "$0")/.."

OUT=${1:-gpu-check.json}
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT" ;; esac
SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/tcvt-gpu-check.XXXXXX")
SWEEP_BACKENDS=${SWEEP_BACKENDS:-cpu gpu}
FAILED=0

log() { echo "== $*" >&2; }
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", b - a }'; }
# A file's text as a JSON string (backslash, quote, control characters escaped).
json_string() {
    awk 'BEGIN { ORS = "" ; print "\"" }
         { gsub(/\\/, "&&"); gsub(/"/, "\\\""); gsub(/\t/, "\\t"); gsub(/\r/, "\\r");
           gsub(/[\001-\010\013\014\016-\037]/, ""); if (NR > 1) print "\\n"; print }
         END { print "\"" }' "$1"
}
# A command's JSON stdout, or null when it printed none.
json_or_null() { if [ -s "$1" ] && head -c1 "$1" | grep -q '[{[]'; then cat "$1"; else echo null; fi; }

# step NAME CMD...: run, time, keep stdout/stderr and the exit code.
step() {
    local name=$1
    shift
    log "$name: $*"
    local t0 t1 rc
    t0=$(now)
    "$@" >"$SCRATCH/$name.out" 2>"$SCRATCH/$name.err"
    rc=$?
    t1=$(now)
    echo "$rc" >"$SCRATCH/$name.rc"
    secs "$t0" "$t1" >"$SCRATCH/$name.s"
    [ "$rc" = 0 ] || { FAILED=1; log "$name: exit $rc (stderr in the JSON)"; }
}
# The JSON object of a finished step: seconds, exit code, stdout as JSON (or text), stderr.
result() {
    local name=$1 as=$2
    printf '{"seconds": %s, "exit_code": %s, ' "$(cat "$SCRATCH/$name.s")" "$(cat "$SCRATCH/$name.rc")"
    if [ "$as" = json ]; then
        printf '"output": %s, ' "$(json_or_null "$SCRATCH/$name.out")"
    else
        printf '"output": %s, ' "$(json_string "$SCRATCH/$name.out")"
    fi
    printf '"stderr": %s}' "$(json_string "$SCRATCH/$name.err")"
}

if [ -n "${TCVT_BIN:-}" ]; then
    BIN=$TCVT_BIN
    echo 0 >"$SCRATCH/build.rc"
    echo 0 >"$SCRATCH/build.s"
    : >"$SCRATCH/build.out"
    echo "TCVT_BIN=$BIN (not built)" >"$SCRATCH/build.err"
else
    step build cargo build --release --locked
    BIN=target/release/tcvt
fi

step info "$BIN" info --json
step validate "$BIN" validate --points 10000 --json
step bench "$BIN" bench --json
step crossover "$BIN" info --json --crossover
SWEEPS=""
for b in $SWEEP_BACKENDS; do
    step "sweep_$b" "$BIN" sweep -o "$SCRATCH/sweep-$b" --backend "$b"
    bytes=$(du -sb "$SCRATCH/sweep-$b" 2>/dev/null | cut -f1)
    SWEEPS="$SWEEPS${SWEEPS:+, }\"$b\": $(result "sweep_$b" text | sed "s/^{/{\"output_bytes\": ${bytes:-0}, /")"
done

{
    printf '{\n'
    printf '"script": "scripts/gpu-check.sh",\n'
    printf '"date_utc": "%s",\n' "$(date -u +%Y-%m-%dT%H:%M:%SZ)"
    printf '"host": %s,\n' "$(uname -a >"$SCRATCH/uname" && json_string "$SCRATCH/uname")"
    printf '"cpu": %s,\n' "$( (grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ //') >"$SCRATCH/cpu"; json_string "$SCRATCH/cpu")"
    printf '"cpu_threads": %s,\n' "$(nproc 2>/dev/null || echo null)"
    printf '"commit": %s,\n' "$( (git rev-parse HEAD 2>/dev/null || echo unknown) >"$SCRATCH/commit"; json_string "$SCRATCH/commit")"
    printf '"nvidia_smi": %s,\n' "$( (nvidia-smi --query-gpu=name,driver_version,clocks.max.sm,memory.total --format=csv,noheader 2>/dev/null || true) >"$SCRATCH/smi"; json_string "$SCRATCH/smi")"
    printf '"build": %s,\n' "$(result build text)"
    printf '"info": %s,\n' "$(result info json)"
    printf '"validate": %s,\n' "$(result validate json)"
    printf '"bench": %s,\n' "$(result bench json)"
    printf '"crossover": %s,\n' "$(result crossover json)"
    printf '"sweep": {%s},\n' "$SWEEPS"
    printf '"failed": %s\n' "$([ "$FAILED" = 0 ] && echo false || echo true)"
    printf '}\n'
} >"$OUT"

log "wrote $OUT"
if [ "${KEEP:-0}" = 1 ]; then
    log "scratch kept in $SCRATCH"
else
    rm -rf "$SCRATCH"
fi
exit "$FAILED"
