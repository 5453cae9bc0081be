#!/usr/bin/env bash
# The README's main job: build, then encode a bundled HDR sample at 4 KB, decode it back in
# the input's layout, and print the metrics of the round trip.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
SPHC=build/cli/sphc
SAMPLE=${1:-samples/equirect-pmndrs-apartment/apartment.exr}
OUT=out/quickstart
mkdir -p "$OUT"
"$SPHC" encode "$SAMPLE" -m cube -b 4096 -o "$OUT/sample.sphc"
"$SPHC" info "$OUT/sample.sphc"
"$SPHC" decode "$OUT/sample.sphc" --like "$SAMPLE" -o "$OUT/sample-decoded.exr"
"$SPHC" metrics "$SAMPLE" "$OUT/sample-decoded.exr"
