#!/bin/bash
# Seeds blob_fuzz: a random merged network pruned to 4-6-12 neurons (a 4 KB blob), by the snnpilot command.
set -euo pipefail
bin=$1 out=$2
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
"$bin" weights init --kind merged --out "$t/m.snnw" >/dev/null
"$bin" prune "$t/m.snnw" --sizes 4,6,12 --no-refit --sequences 2 --steps 50 --out "$out/small.snnw" >/dev/null
