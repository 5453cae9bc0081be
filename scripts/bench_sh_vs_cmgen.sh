#!/bin/bash
# SH projection, sphc against Filament's cmgen, side by side on one 4096 x 2048 HDR equirect
# (real data upsampled with oiiotool). Both whole processes, 3 bands = 9 coefficients per channel
# (cmgen's --sh=3 counts bands). Prints wall times and compares the coefficients after aligning
# conventions (see docs/poly.md "Speed against cmgen").
#
# Usage: scripts/bench_sh_vs_cmgen.sh [build dir] [input exr] [runs]
# Needs: cmgen (Debian libfilament-tools; for this benchmark only), oiiotool, python3.
set -euo pipefail
BUILD=${1:-build}
SOURCE=${2:-$(dirname "$0")/../../shared/data/hdr/pmndrs-city.exr}
RUNS=${3:-3}
SPHC=$BUILD/cli/sphc
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
command -v cmgen >/dev/null || { echo "cmgen not found (apt-get install -y libfilament-tools)" >&2; exit 2; }
[ -x "$SPHC" ] || { echo "$SPHC not built" >&2; exit 2; }
INPUT=$WORK/input-4096x2048.exr
oiiotool "$SOURCE" --resize 4096x2048 -d float --compression zip -o "$INPUT"

best() {  # best wall time of $RUNS runs of "$@", in seconds
  local best=0 t start
  for _ in $(seq "$RUNS"); do
    start=$(date +%s%N)
    "$@" >/dev/null 2>&1
    t=$(( $(date +%s%N) - start ))
    if [ "$best" -eq 0 ] || [ "$t" -lt "$best" ]; then best=$t; fi
  done
  awk -v ns="$best" 'BEGIN { printf "%.3f", ns / 1e9 }'
}

# --sh-window=no: cmgen windows by default; compare unwindowed coefficients.
CMGEN_TIME=$(best cmgen --quiet --sh=3 --sh-window=no --sh-output="$WORK/cmgen.txt" "$INPUT")
SPHC_TIME=$(best "$SPHC" encode -q -m sh:bands=3 --no-metrics -o "$WORK/sphc.sphc" "$INPUT")
echo "input: 4096x2048 float EXR from $(basename "$SOURCE"), best of $RUNS runs, $(nproc) cores"
echo "cmgen --sh=3            : ${CMGEN_TIME} s"
echo "sphc encode -m sh:bands=3: ${SPHC_TIME} s"
"$SPHC" encode -q -m sh:bands=3 --no-metrics --threads 1 -o "$WORK/sphc1.sphc" "$INPUT"
cmp -s "$WORK/sphc.sphc" "$WORK/sphc1.sphc" && echo "sphc blob identical with 1 thread and all threads"

python3 - "$WORK/cmgen.txt" "$WORK/sphc.sphc" <<'PY'
import math, re, struct, sys
# cmgen writes one "(r, g, b)" triple per line in Filament's order l(l+1)+m of its y-up frame.
text = open(sys.argv[1]).read()
cm = [tuple(float(v) for v in t) for t in re.findall(r"\(\s*([-\d.e+]+),\s*([-\d.e+]+),\s*([-\d.e+]+)\s*\)", text)]
blob = open(sys.argv[2], "rb").read()
# The payload is the last 9 * 3 f32 before the CRC32 (format/SPEC.md, poly section).
vals = struct.unpack("<27f", blob[-4 - 108:-4])
ours = [vals[3 * i:3 * i + 3] for i in range(9)]
print("coefficients (R channel), cmgen vs sphc:")
for i in range(9):
    print(f"  {i}: {cm[i][0]: .6f}  {ours[i][0]: .6f}")
# Align conventions. cmgen works in Filament's y-up frame; sphc is z up (spherical_image.h).
# Matching the l = 1 dipoles shows the frames are related by the cyclic permutation
# (x_f, y_f, z_f) = (y, z, x); both use real SH with the Condon-Shortley phase, orthonormal on
# the sphere, unwindowed (--sh-window=no), radiance (no --sh-irradiance). So sphc's coefficients
# are re-expressed in cmgen's frame band by band: solve A c_f = b on generic directions.
def basis(l, x, y, z):
    k0 = 0.5 / math.sqrt(math.pi); k1 = math.sqrt(3 / (4 * math.pi)); k2 = 0.5 * math.sqrt(15 / math.pi)
    if l == 0: return [k0]
    if l == 1: return [-k1 * y, k1 * z, -k1 * x]
    return [k2 * x * y, -k2 * y * z, 0.25 * math.sqrt(5 / math.pi) * (3 * z * z - 1), -k2 * x * z, 0.5 * k2 * (x * x - y * y)]
def solve(a, b):
    n = len(b); m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c])); m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]; m[r] = [u - f * v for u, v in zip(m[r], m[c])]
    return [m[i][n] / m[i][i] for i in range(n)]
dirs = []
for k in range(7):
    t = 0.3 + 0.37 * k; p = 1.1 + 2.3 * k
    dirs.append((math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)))
aligned = [[0.0] * 3 for _ in range(9)]
for l in range(3):
    idx = list(range(l * l, (l + 1) * (l + 1))); n = len(idx)
    a = [basis(l, *d) for d in dirs[:n]]
    for ch in range(3):
        # sphc direction of the cmgen direction (xf, yf, zf): x = zf, y = xf, z = yf.
        b = [sum(ours[i][ch] * v for i, v in zip(idx, basis(l, d[2], d[0], d[1]))) for d in dirs[:n]]
        for i, v in zip(idx, solve(a, b)): aligned[i][ch] = v
worst = 0.0
print("coefficient  cmgen (R, G, B)                      sphc aligned (R, G, B)")
for i in range(9):
    print(f"  {i}: " + " ".join(f"{v: .5f}" for v in cm[i]) + "   " + " ".join(f"{v: .5f}" for v in aligned[i]))
    worst = max(worst, max(abs(a - b) for a, b in zip(cm[i], aligned[i])))
scale = max(abs(v) for c in cm for v in c)
print(f"largest difference {worst:.5f} = {100 * worst / scale:.3f}% of the largest coefficient")
PY
