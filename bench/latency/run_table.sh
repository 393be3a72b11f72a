#!/usr/bin/env bash
# The latency benchmark, whole: per transport (intra, shm and udp in two processes), at 500 Hz and
# flat out, a raw Fast DDS ping-pong of the same messages and the merged_snn pipeline; the 10 kHz loss
# check; a weight blob pushed during a 500 Hz stream. Writes OUT.md and OUT.json (bench/README.md).
#
#   bench/latency/run_table.sh [--steps N] [--loss-steps N] [--blob-steps N] [--out PREFIX] [--build DIR]
#                              [-- MORE]   (MORE goes to snnpilot_latency --table, e.g. --sections 500,blob
#                                           --spin-us 200; see bench/README.md)
#
# 100,000 steps at 500 Hz is 200 s a row (about 30 min in all); --steps 5000 gives a quick look.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
build="$here/build/release"
steps=100000
loss_steps=100000
blob_steps=10000
out="$build/latency_table"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --loss-steps) loss_steps="$2"; shift 2 ;;
    --blob-steps) blob_steps="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "run_table.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
snnpilot="$build/bin/snnpilot"
latency="$build/bench/snnpilot_latency"
for exe in "$snnpilot" "$latency"; do
  [[ -x "$exe" ]] || { echo "run_table.sh: $exe missing; build it: cmake --build $build --target snnpilot snnpilot_latency" >&2; exit 1; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The network flown (full merged 150-150-130, activity tuned to ~15 %) and the blob pushed (the same size).
"$snnpilot" weights init --kind merged --seed 7 --out "$work/merged.snnw"
echo "load average: $(cat /proc/loadavg)"
"$latency" --table --model "$work/merged.snnw" --blob "$work/merged.snnw" --steps "$steps" \
  --loss-steps "$loss_steps" --blob-steps "$blob_steps" --out "$out" "$@"
