#!/usr/bin/env python3
"""f32 against quantized (q) storage of each family with a quantized form, at equal budgets.

Runs `sphc eval` once per precision on the given maps and prints a markdown table of the
geometric-mean RMSE and SSIM per model and budget, and the bytes q needs to reach the f32
form's error (issue 8: at most half). Usage:
  scripts/quantized_figures.py [--sphc build/cli/sphc] [--budgets 512,1024,4096] [-m MODEL ...] MAP...
(-m, repeatable, replaces the default model list; --out DIR keeps the two eval reports there.)
"""
import argparse, json, math, os, subprocess, sys, tempfile

MODELS = ["sh", "cube", "healpix", "icosa", "wavelet2d:map=cube", "wavelet2d:map=polar", "haar", "wavelet-linear", "srbf", "mix"]

def sweep(sphc, maps, budgets, precision, out, models):
    cmd = [sphc, "eval", *maps, "-b", budgets, "--precision", precision, "--json", out, "-j", "2", "-q"]
    for m in models:
        cmd += ["-m", m]
    subprocess.run(cmd, check=False)
    return json.load(open(out))

def geo(xs):
    xs = [x for x in xs if x > 0]
    return math.exp(sum(map(math.log, xs)) / len(xs)) if xs else float("nan")

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sphc", default="build/cli/sphc")
    ap.add_argument("--budgets", default="256,512,1024,2048,4096,8192")
    ap.add_argument("-m", "--model", action="append", help="model spec (repeatable; default: every family with a q form)")
    ap.add_argument("--out", help="folder for the f32 and q eval reports (default: a temporary one, removed)")
    ap.add_argument("maps", nargs="+")
    a = ap.parse_args()
    models = a.model or MODELS
    with tempfile.TemporaryDirectory() as tmp:
        if a.out:
            os.makedirs(a.out, exist_ok=True)
        table(a, models, a.out or tmp)

def table(a, models, tmp):
    rows = {}
    for p in ("f32", "q"):
        print(f"sweeping {p} ...", file=sys.stderr)
        for r in sweep(a.sphc, a.maps, a.budgets, p, os.path.join(tmp, p + ".json"), models)["rows"]:
            if r.get("rmse") is None:  # skipped or failed rows (e.g. a budget below the model's minimum)
                continue
            rows.setdefault((p, r["spec"], r["budget"]), []).append(r)
    budgets = [int(b) for b in a.budgets.split(",")]
    print("| model | budget | f32 rmse | f32 ssim | q rmse | q ssim | q bytes for the f32 rmse |")
    print("|---|---|---|---|---|---|---|")
    for m in models:
        for b in budgets:
            f = rows.get(("f32", m, b)); q = rows.get(("q", m, b))
            if not f or not q:
                continue
            fr, qr = geo([r["rmse"] for r in f]), geo([r["rmse"] for r in q])
            # smallest q budget whose geometric-mean rmse is <= fr
            need = next((bb for bb in budgets if rows.get(("q", m, bb)) and geo([r["rmse"] for r in rows[("q", m, bb)]]) <= fr), None)
            print(f"| `{m}` | {b} | {fr:.4g} | {geo([r['ssim'] for r in f]):.3f} | {qr:.4g} | "
                  f"{geo([r['ssim'] for r in q]):.3f} | {need if need else '> ' + str(budgets[-1])} |")

if __name__ == "__main__":
    main()
