#!/bin/bash
# SH projection, sphc against Filament's cmgen, side by side on one 4096 x 2048 HDR equirect
# (real data upsampled with oiiotool). Whole processes, alternating (cmgen, sphc), (sphc,
# cmgen), ... so that both see the same machine load; median wall and CPU time (user + sys of
# the process and its threads) per program and band count, with the load average. cmgen's
# --sh=N counts bands: N = 3 is its default (9 coefficients), N = 9 is 81 coefficients. sphc
# runs without metrics (cmgen measures no error either); one extra run with the default metrics
# shows what those cost, `sphc --version` the cost of starting the process. Then the
# coefficients are compared after aligning the conventions (see docs/poly.md "Speed against cmgen").
#
# Usage: scripts/bench_sh_vs_cmgen.sh [build dir] [input exr] [runs] [band counts] [metrics runs]
#   defaults: build, ../shared/data/hdr/pmndrs-city.exr, 5, "3 9", 1
#   SPHC_BASELINE=/path/to/older/sphc adds that binary to the alternation (before/after figures).
# Needs: cmgen (Debian libfilament-tools; for this benchmark only), oiiotool, python3.
set -euo pipefail
BUILD=${1:-build}
SOURCE=${2:-$(dirname "$0")/../../shared/data/hdr/pmndrs-city.exr}
RUNS=${3:-5}
BANDS=${4:-"3 9"}
METRICS_RUNS=${5:-1}
SPHC=$BUILD/cli/sphc
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
command -v cmgen >/dev/null || { echo "cmgen not found (apt-get install -y libfilament-tools)" >&2; exit 2; }
[ -x "$SPHC" ] || { echo "$SPHC not built" >&2; exit 2; }
INPUT=$WORK/input-4096x2048.exr
oiiotool "$SOURCE" --resize 4096x2048 -d float --compression zip -o "$INPUT"

python3 - "$SPHC" "$INPUT" "$WORK" "$RUNS" "$BANDS" "$METRICS_RUNS" "$(basename "$SOURCE")" "${SPHC_BASELINE:-}" <<'PY'
import math, os, re, statistics, struct, subprocess, sys, time

sphc, image, work, runs, bands_list, metrics_runs, source, baseline = sys.argv[1:9]
runs, metrics_runs = int(runs), int(metrics_runs)
bands_list = [int(b) for b in bands_list.split()]

def run(cmd):
    """Wall and CPU seconds (user + sys of the process and all its threads) of one run."""
    load = os.getloadavg()[0]
    start = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}")
    return wall, usage.ru_utime + usage.ru_stime, (load + os.getloadavg()[0]) / 2

def cmgen_cmd(n): return ["cmgen", "--quiet", f"--sh={n}", "--sh-window=no", f"--sh-output={work}/cmgen{n}.txt", image]
def sphc_cmd(n, *extra, binary=sphc, out="sphc"):
    return [binary, "encode", "-q", "-m", f"sh:bands={n}", *extra, "-o", f"{work}/{out}{n}.sphc", image]

print(f"input: 4096x2048 float EXR (zip) from {source}, {os.cpu_count()} cores, {runs} alternating runs per program")
print(f"{'program':40} {'wall median':>11} {'(min)':>7} {'CPU median':>10} {'load':>5}")
results = {}
for n in bands_list:
    order = [("cmgen", cmgen_cmd(n)), ("sphc", sphc_cmd(n, "--no-metrics"))]
    labels = [("cmgen", f"cmgen --sh={n} --sh-window=no"), ("sphc", f"sphc encode -m sh:bands={n} --no-metrics")]
    if baseline:
        order.append(("baseline", sphc_cmd(n, "--no-metrics", binary=baseline, out="baseline")))
        labels.append(("baseline", f"  the same, SPHC_BASELINE"))
    rows = {name: [] for name, _ in order}
    for r in range(runs):
        for name, cmd in (order if r % 2 == 0 else order[::-1]):
            rows[name].append(run(cmd))
    for name, label in labels:
        walls, cpus, loads = zip(*rows[name])
        results[(name, n)] = (statistics.median(walls), statistics.median(cpus))
        print(f"{label:40} {statistics.median(walls):10.3f}s {min(walls):6.3f}s {statistics.median(cpus):9.3f}s "
              f"{statistics.mean(loads):5.1f}")
    cw, cc = results[("cmgen", n)]
    sw, sc = results[("sphc", n)]
    print(f"  {n} bands: sphc / cmgen = {sw / cw:.2f} wall, {sc / cc:.2f} CPU")
# The fixed cost of starting the process: the dynamic loader resolving the libraries.
start = [run([sphc, "--version"]) for _ in range(runs)]
walls, cpus, loads = zip(*start)
print(f"{'sphc --version (process start)':40} {statistics.median(walls):10.3f}s {min(walls):6.3f}s "
      f"{statistics.median(cpus):9.3f}s {statistics.mean(loads):5.1f}")
for n in bands_list[-1:]:
    for _ in range(metrics_runs):
        wall, cpu, load = run(sphc_cmd(n))
        print(f"{'sphc encode -m sh:bands=' + str(n) + ' (metrics)':40} {wall:10.3f}s {'':7} {cpu:9.3f}s {load:5.1f}")

# Same bytes for any thread count.
for n in bands_list:
    one = f"{work}/sphc{n}-1thread.sphc"
    subprocess.run([sphc, "encode", "-q", "-m", f"sh:bands={n}", "--no-metrics", "--threads", "1", "-o", one, image], check=True)
    subprocess.run(sphc_cmd(n, "--no-metrics"), check=True)
    same = open(one, "rb").read() == open(f"{work}/sphc{n}.sphc", "rb").read()
    print(f"{n} bands: sphc blob {'identical' if same else 'DIFFERS'} with 1 thread and all threads")

# Align conventions. cmgen works in Filament's y-up frame; sphc is z up (spherical_image.h).
# Matching the l = 1 dipoles shows the frames are related by the cyclic permutation
# (x_f, y_f, z_f) = (y, z, x), a rotation; both use real SH with the Condon-Shortley phase,
# orthonormal on the sphere, index l (l + 1) + m, unwindowed (--sh-window=no), radiance (no
# --sh-irradiance). So sphc's coefficients are re-expressed in cmgen's frame band by band: the
# least-squares solution of A c_f = b on generic directions, A = cmgen's band-l functions there,
# b = sphc's band-l expansion at the same physical directions.
def sh_band(l, x, y, z):
    """Real orthonormal SH of band l with the Condon-Shortley phase, m = -l..l (sphc's sh.cpp)."""
    phi, ct = math.atan2(y, x), max(-1.0, min(1.0, z))
    st = math.sqrt(max(0.0, 1 - ct * ct))
    out = []
    for m in range(-l, l + 1):
        am = abs(m)
        pmm = 1.0  # P_am^am with the Condon-Shortley phase, then up to P_l^am
        for i in range(1, am + 1): pmm *= -(2 * i - 1) * st
        p_prev, p = 0.0, pmm
        for ll in range(am + 1, l + 1):
            p_prev, p = p, ((2 * ll - 1) * ct * p - (ll + am - 1) * p_prev) / (ll - am)
        k = math.sqrt((2 * l + 1) / (4 * math.pi) * math.factorial(l - am) / math.factorial(l + am))
        out.append(k * p if m == 0 else math.sqrt(2) * k * p * (math.cos(am * phi) if m > 0 else math.sin(am * phi)))
    return out

def least_squares(a, b):
    n = len(a[0])
    m = [[sum(r[i] * r[j] for r in a) for j in range(n)] + [sum(r[i] * v for r, v in zip(a, b))] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c])); m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]; m[r] = [u - f * v for u, v in zip(m[r], m[c])]
    return [m[i][n] / m[i][i] for i in range(n)]

for n in bands_list:
    text = open(f"{work}/cmgen{n}.txt").read()
    cm = [tuple(float(v) for v in t) for t in
          re.findall(r"\(\s*([-\d.e+]+),\s*([-\d.e+]+),\s*([-\d.e+]+)\s*\)", text)]
    count = n * n
    blob = open(f"{work}/sphc{n}.sphc", "rb").read()
    # The payload is the last n^2 * 3 f32 before the CRC32 (format/SPEC.md, poly section).
    vals = struct.unpack(f"<{3 * count}f", blob[-4 - 12 * count:-4])
    ours = [vals[3 * i:3 * i + 3] for i in range(count)]
    dirs = []
    for k in range(6 * n + 6):
        t = math.acos(1 - 2 * (k + 0.5) / (6 * n + 6)); p = 2.399963 * k
        dirs.append((math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)))
    aligned = [[0.0] * 3 for _ in range(count)]
    for l in range(n):
        idx = range(l * l, (l + 1) * (l + 1))
        a = [sh_band(l, *d) for d in dirs]
        for ch in range(3):
            # The sphc direction of cmgen direction (xf, yf, zf): x = zf, y = xf, z = yf.
            b = [sum(ours[i][ch] * v for i, v in zip(idx, sh_band(l, d[2], d[0], d[1]))) for d in dirs]
            for i, v in zip(idx, least_squares(a, b)): aligned[i][ch] = v
    scale = max(abs(v) for c in cm for v in c)
    worst = max(abs(x - y) for i in range(count) for x, y in zip(cm[i], aligned[i]))
    band_worst = [max(abs(x - y) for i in range(l * l, (l + 1) ** 2) for x, y in zip(cm[i], aligned[i])) for l in range(n)]
    print(f"{n} bands: coefficients, cmgen (R, G, B) | sphc aligned (R, G, B), first 9 of {count}:")
    for i in range(min(9, count)):
        print(f"  {i}: " + " ".join(f"{v: .5f}" for v in cm[i]) + " | " + " ".join(f"{v: .5f}" for v in aligned[i]))
    print(f"  largest difference {worst:.5f} = {100 * worst / scale:.3f}% of the largest coefficient "
          f"({scale:.4f}); per band: " + " ".join(f"{w:.4f}" for w in band_worst))
PY
