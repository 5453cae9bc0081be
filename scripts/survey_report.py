#!/usr/bin/env python3
"""Writes docs/results.md from the merged sweep reports of scripts/reproduce_survey.sh.

Every figure comes from the reports given on the command line (sphc eval --json output, one per
data set, domain and precision, named <set>-<domain>.json for f32 and <set>-<domain>-q.json for
the quantized sweep, whose models are reported as NAME@q): the geometric means over the maps of a
set (survey Sec. 6.1), which representation wins at which size, and the survey's conclusions
(Sec. 6 and 8) checked point by point against those numbers, once with the survey's f32 storage
and once with the quantized forms added.

The file's hand-written part, from the heading PRESERVED_HEADING on (kept by other work, e.g.
the comparison against image codecs), is kept verbatim when the file is rewritten.
"""
import argparse
import json
import math
import os
import statistics

MIXTURE, WAVELET, GRID, BASIS = "mixture", "wavelet", "grid", "basis"
PRESERVED_HEADING = "## Against image codecs"


def group_of(section):
    if section.startswith("5"):
        return MIXTURE
    if section.startswith("3.8"):
        return WAVELET
    if section.startswith("3"):
        return GRID
    return BASIS


def load(paths):
    results = {}
    for path in paths:
        name = os.path.basename(path)[:-len(".json")]
        suffix = ""
        if name.endswith("-q"):
            name_f32, suffix = name[:-2], "@q"
        else:
            name_f32 = name
        data_set, domain = name_f32.rsplit("-", 1)
        report = json.load(open(path))
        entry = results.setdefault((data_set, domain), {"points": {}, "rows": [], "svgs": []})
        for p in report["summary"]:
            if p["dataset"] != "all" or p["rmse"] is None:
                continue
            entry["points"].setdefault(p["model"] + suffix, {})[p["budget"]] = p
        for r in report["rows"]:
            r = dict(r)
            r["spec"] = r["spec"] + suffix
            entry["rows"].append(r)
        entry["svgs"].append(name + ".svg")
    return results


def only_f32(results):
    """The same results without the quantized models (the survey's storage)."""
    out = {}
    for key, entry in results.items():
        out[key] = dict(entry)
        out[key]["points"] = {m: p for m, p in entry["points"].items() if "@" not in m}
    return out


def quantized_where_possible(results):
    """Each family in its quantized form where it has one (NAME@q reported as NAME), else f32."""
    out = {}
    for key, entry in results.items():
        pts = entry["points"]
        out[key] = dict(entry)
        out[key]["points"] = {m: pts.get(m + "@q", p) for m, p in pts.items() if "@" not in m}
    return out


def preserved_part(path):
    """The hand-written tail of the existing file, from PRESERVED_HEADING on, verbatim."""
    if not os.path.exists(path):
        return ""
    text = open(path).read()
    at = text.find("\n" + PRESERVED_HEADING)
    if text.startswith(PRESERVED_HEADING):
        at = -1
    elif at < 0:
        return ""
    return text[at + 1:]


def fmt(v, digits=4):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"


def verdict(support, total):
    if total == 0:
        return "not testable"
    if support * 3 >= total * 2:
        return "reproduced"
    if support * 3 <= total:
        return "refuted"
    return "partly reproduced"


class Checker:
    def __init__(self, results, groups):
        self.results, self.groups = results, groups

    def members(self, key, group):
        return [m for m in self.results[key]["points"] if self.groups.get(m) == group]

    def budgets(self, key):
        return sorted({b for m in self.results[key]["points"].values() for b in m})

    def value(self, key, model, budget, metric="rmse"):
        p = self.results[key]["points"].get(model, {}).get(budget)
        return None if p is None or p[metric] is None else p[metric]

    def best(self, key, models, budget, metric="rmse"):
        vals = [(self.value(key, m, budget, metric), m) for m in models]
        vals = [v for v in vals if v[0] is not None]
        if not vals:
            return None, None
        return (min(vals) if metric != "ssim" else max(vals))

    def keys(self, domain, sets=None):
        return [k for k in sorted(self.results) if k[1] == domain and (sets is None or k[0] in sets)]

    def group_against_rest(self, domain, groups, budget_ok, sets=None, group_wins=True):
        """Per data set and budget, the best model of `groups` against the best of all the others:
        (cases supporting the claim that the group wins, or loses when not group_wins, cases,
        evidence)."""
        s = t = 0
        ev = []
        for key in self.keys(domain, sets):
            pts = self.results[key]["points"]
            group = [m for m in pts if self.groups.get(m) in groups]
            rest = [m for m in pts if self.groups.get(m) not in groups]
            for b in [b for b in self.budgets(key) if budget_ok(b)]:
                bg, mg = self.best(key, group, b)
                br, mr = self.best(key, rest, b)
                if bg is None or br is None:
                    continue
                t += 1
                s += (bg < br) if group_wins else (bg > br)
                where = f"{key[0]} " if sets is None or len(sets) > 1 else ""
                ev.append(f"{where}{b} B: {mg} {fmt(bg)} vs {mr} {fmt(br)}")
        return s, t, "; ".join(ev)


def claims(c):
    out = []

    def add(section, claim, support, total, evidence):
        out.append((section, claim, verdict(support, total), f"{support} of {total} cases. " + evidence))

    # 1. Mixtures below 1000 bytes.
    add("6.1, 8", "Below 1000 bytes lobe mixture models are the clear winner (RMSE, sphere).",
        *c.group_against_rest("sphere", {MIXTURE}, lambda b: b <= 1024))

    # 2. Wavelets for HDR at mid to high sizes.
    add("6.1, 8", "In the long run (>= 4 KB) the adaptive wavelets beat everything else for HDR data (RMSE).",
        *c.group_against_rest("sphere", {WAVELET}, lambda b: b >= 4096, sets={"hdr"}))

    # 3. Grids very similar.
    ratios = []
    for key in c.keys("sphere"):
        grids = [m for m in c.members(key, GRID) if not m.startswith("polar")]
        for b in c.budgets(key):
            vals = [c.value(key, m, b) for m in grids]
            vals = [v for v in vals if v]
            if len(vals) >= 3:
                ratios.append(max(vals) / min(vals))
    s = sum(r <= 1.3 for r in ratios)
    add("6.1", "Most grid models (polar aside) perform very similarly: max/min RMSE of the grids at a size <= 1.3.",
        s, len(ratios), "Ratios: " + ", ".join(fmt(r, 3) for r in ratios))

    # Ranks among grids.
    def ranks(model, domain, metric="rmse", sets=None):
        res = []
        for key in c.keys(domain, sets):
            grids = c.members(key, GRID)
            if model not in grids:
                continue
            for b in c.budgets(key):
                vals = [(c.value(key, m, b, metric), m) for m in grids]
                vals = [v for v in vals if v[0] is not None]
                if len(vals) < 3 or all(m != model for _, m in vals):
                    continue
                order = sorted(vals, reverse=(metric == "ssim"))
                res.append(([m for _, m in order].index(model) + 1, len(order)))
        return res

    r = ranks("polar", "sphere")
    add("6.1", "Polar coordinates are worse than many other grid models (rank in the worse half of the grids).",
        sum(k > n / 2 for k, n in r), len(r), "Ranks (1 = best): " + ", ".join(f"{k}/{n}" for k, n in r))

    # 5./6. SH against grids.
    s = t = 0
    s2 = t2 = 0
    ev = []
    for key in c.keys("sphere"):
        if "sh" not in c.results[key]["points"]:
            continue
        for b in c.budgets(key):
            grids = [c.value(key, m, b) for m in c.members(key, GRID)]
            grids = [v for v in grids if v is not None]
            sh = c.value(key, "sh", b)
            if sh is None or len(grids) < 2:
                continue
            t += 1
            s += sh < statistics.median(grids)
            if key[0] in ("hdr", "ndf"):
                gs = [c.value(key, m, b, "ssim") for m in c.members(key, GRID)]
                gs = [v for v in gs if v is not None]
                t2 += 1
                s2 += c.value(key, "sh", b, "ssim") < statistics.median(gs)
            ev.append(f"{key[0]} {b} B: sh {fmt(sh)} vs grid median {fmt(statistics.median(grids))}")
    add("6.1", "SH (no windowing) is slightly better than the mapping-based methods in RMSE (below the grids' median).",
        s, t, "; ".join(ev))
    add("6.1", "SH ringing costs SSIM: SH is worse than the grids' median SSIM for HDR and NDF.", s2, t2, "")

    r = ranks("healpix", "sphere") + ranks("icosa", "sphere")
    add("6.1", "HEALPix and icosahedral maps are robust for any data (rank in the better half of the grids).",
        sum(k <= (n + 1) / 2 for k, n in r), len(r), "Ranks: " + ", ".join(f"{k}/{n}" for k, n in r))
    r = ranks("cube", "sphere", sets={"ndf"})
    add("6.1", "The cube map fails on NDF data over most sizes (rank in the worse half of the grids).",
        sum(k > n / 2 for k, n in r), len(r), "Ranks: " + ", ".join(f"{k}/{n}" for k, n in r))

    # Hemisphere.
    r = ranks("octa", "hemi") + ranks("octa", "hemi", "ssim")
    add("6.2", "On the hemisphere the octahedral map is the best grid model in RMSE and SSIM.",
        sum(k == 1 for k, n in r), len(r), "Ranks: " + ", ".join(f"{k}/{n}" for k, n in r))
    s = t = 0
    ev = []
    s2 = t2 = 0
    for key in c.keys("hemi"):
        pts = c.results[key]["points"]
        hemi_bases = [m for m in ("hsh", "zernike", "hbasis") if m in pts]
        if not hemi_bases:
            continue
        for b in c.budgets(key):
            bh, mh = c.best(key, hemi_bases, b)
            rivals = [m for m in c.members(key, GRID)] + (["sh"] if "sh" in pts else [])
            br, mr = c.best(key, rivals, b)
            if bh is None or br is None:
                continue
            t += 1
            s += bh < br
            ev.append(f"{key[0]} {b} B: {mh} {fmt(bh)} vs {mr} {fmt(br)}")
            mk = c.value(key, "makhotkin", b)
            if mk is not None:
                t2 += 1
                s2 += mk > bh
    add("6.2", "Hemispherical bases (HSH, Zernike, H-basis) compress better than SH and the grids on the hemisphere.",
        s, t, "; ".join(ev))
    add("6.2", "Makhotkin's basis is worse than the other hemispherical bases.", s2, t2, "")

    # Wavelets below 1000 bytes (6.1): they cannot compete with the best other model.
    add("6.1", "The wavelets cannot compete below 1000 bytes (a non-wavelet model has lower RMSE).",
        *c.group_against_rest("sphere", {WAVELET}, lambda b: b <= 1024, group_wins=False))

    # Wavelets on LDR at >= 4 KB (6.1): the tree's overhead is too large for uniform data.
    add("6.1", "On the (uniform) LDR data the wavelets' overhead does not pay: at >= 4 KB another model has lower RMSE.",
        *c.group_against_rest("sphere", {WAVELET}, lambda b: b >= 4096, sets={"ldr"}, group_wins=False))

    # Fixed-centre SRBF (6.1): not better than the mapping models in general.
    s = t = 0
    ev = []
    for key in c.keys("sphere"):
        if "srbf" not in c.results[key]["points"]:
            continue
        for b in c.budgets(key):
            v = c.value(key, "srbf", b)
            bg, mg = c.best(key, c.members(key, GRID), b)
            if v is None or bg is None:
                continue
            t += 1
            s += v >= bg
            ev.append(f"{key[0]} {b} B: srbf {fmt(v)} vs {mg} {fmt(bg)}")
    add("6.1", "Fixed centres and exponents (srbf) are not better than the best mapping model.", s, t, "; ".join(ev))

    # Isocube against cube (8): not worth the extra cost, i.e. no clear gain in RMSE.
    ratios = []
    for key in c.keys("sphere"):
        for b in c.budgets(key):
            a, i = c.value(key, "cube", b), c.value(key, "isocube", b)
            if a and i:
                ratios.append(i / a)
    add("8", "The isocube is not worth its extra cost over the cube map (isocube RMSE >= 0.95 x cube's).",
        sum(r >= 0.95 for r in ratios), len(ratios), "isocube/cube: " + ", ".join(fmt(r, 3) for r in ratios))

    # HSH slightly worse than Zernike and H-basis (6.2).
    s = t = 0
    ev = []
    for key in c.keys("hemi"):
        for b in c.budgets(key):
            h, z, hb = c.value(key, "hsh", b), c.value(key, "zernike", b), c.value(key, "hbasis", b)
            if h is None or z is None or hb is None:
                continue
            t += 1
            s += h > min(z, hb)
            ev.append(f"{key[0]} {b} B: hsh {fmt(h)}, zernike {fmt(z)}, hbasis {fmt(hb)}")
    add("6.2", "HSH is often slightly worse than Zernike and the H-basis.", s, t, "; ".join(ev))

    # Mixtures and wavelets give the best compression on the hemisphere too (6.2).
    add("6.2", "On the hemisphere mixtures (and wavelets) again have the best compression at <= 1 KB.",
        *c.group_against_rest("hemi", {MIXTURE, WAVELET}, lambda b: b <= 1024))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seconds", type=int, default=0)
    ap.add_argument("--maps-per-set", default="")
    ap.add_argument("--budgets", default="")
    ap.add_argument("--mixture-budgets", default="")
    ap.add_argument("--note", default="", help="a remark on the run, printed under its parameters")
    ap.add_argument("--row-timeout", default="")
    ap.add_argument("--max-texels", default="")
    ap.add_argument("--commit", default="")
    ap.add_argument("--load", default="")
    ap.add_argument("--cpu", default="", help="bash `times` line of the run's children: user and system CPU")
    ap.add_argument("reports", nargs="+")
    a = ap.parse_args()
    models = json.load(open(a.models))
    groups = {m["name"]: group_of(m["survey_section"]) for m in models}
    groups.update({m["name"] + "@q": group_of(m["survey_section"]) for m in models if m.get("quantized")})
    preserved = preserved_part(a.out)
    results = load(a.reports)
    c = Checker(only_f32(results), groups)
    cq = Checker(quantized_where_possible(results), groups)
    has_q = any("@" in m for k in results for m in results[k]["points"])

    L = []
    L.append("# Reproducing the survey's comparison (Sec. 6)\n")
    L.append("Generated by `scripts/reproduce_survey.sh` (do not edit by hand): every number below is a "
             "geometric mean over the maps of a data set (survey Sec. 6.1) of `sphc eval` rows, measured on the "
             "decoded blobs at the input's pixel centres. Sizes are whole blobs (header, config, payload, "
             "checksum) in bytes, stored as f32 like the survey; models named NAME@q are the same families "
             "with quantized, range-coded storage (`--precision q`, format version 2).\n")
    inputs = sorted({r["input"] for k in results for r in results[k]["rows"]})
    failed = sum(r["status"] == "failed" for k in results for r in results[k]["rows"])
    timed_out = sum(r["status"] == "timeout" for k in results for r in results[k]["rows"])
    not_started = sum(r["status"] == "timeout" and r.get("error", "").startswith("not started")
                      for k in results for r in results[k]["rows"])
    skipped = sum(r["status"] == "skipped" for k in results for r in results[k]["rows"])
    total = sum(len(results[k]["rows"]) for k in results)
    texels = (f" Inputs were halved (2x2 box means) to at most {a.max_texels} texels (`--max-texels`), "
              "so the rows measure against the halved maps." if a.max_texels not in ("", "0") else "")
    cap = (f" Each row was capped at {a.row_timeout} s of wall time (`--row-timeout`) and the sweeps "
           f"at their time budget (`--time-budget`); {timed_out - not_started} rows timed out and {not_started} were not "
           "started in time; they are missing from the means (a mean over fewer maps is marked *, a model and size "
           "without any finished row shows –)." if a.row_timeout else "")
    L.append(f"Run: {a.maps_per_set} maps per data set, budgets {a.budgets} bytes (mixture families: "
             f"{a.mixture_budgets}), {len(models)} registered families, {total} rows ({skipped} skipped: budget "
             f"below a model's smallest size; {failed} failed; {timed_out} timed out), {a.seconds // 60} min "
             f"{a.seconds % 60} s wall time on a shared 2-core machine"
             + (f" (CPU of the run, user and system: {a.cpu}; load average {a.load})" if a.cpu else "")
             + (f", at commit `{a.commit}`" if a.commit else "") + "." + texels + cap +
             " Timings (encode_s, lookup_ns) are wall-clock on that machine and noisy; errors and sizes are "
             "deterministic.\n")
    if a.note:
        L.append(a.note + "\n")
    L.append("Maps: " + ", ".join(f"`{os.path.relpath(i, os.path.dirname(os.path.dirname(i)))}`" for i in inputs) + "\n")

    L.append("## The survey's conclusions, checked\n")
    L.append("Each claim of Sec. 6 and 8 as a test on the geometric means below; the verdict is *reproduced* "
             "when at least two thirds of the cases support it, *refuted* when at most one third do. First with "
             "the survey's f32 storage, then with every family in its quantized form where it has one (NAME@q, "
             "f32 for the others).\n")
    L.append("| survey | claim | verdict (f32) | evidence (f32) |" + (" verdict, q where possible | evidence, q where possible |" if has_q else "")
             + "\n|---|---|---|---|" + ("---|---|" if has_q else ""))
    with_q = claims(cq) if has_q else []
    for i, (section, claim, v, ev) in enumerate(claims(c)):
        line = f"| {section} | {claim} | **{v}** | {ev} |"
        if has_q:
            line += f" **{with_q[i][2]}** | {with_q[i][3]} |"
        L.append(line)
    L.append("")

    for key in sorted(results, key=lambda k: (k[1] != "sphere", k[0])):
        data_set, domain = key
        pts = results[key]["points"]
        budgets = c.budgets(key)
        L.append(f"## {data_set}, {domain}\n")
        for svg in results[key]["svgs"]:
            L.append(f"![{data_set} {domain} {svg}](results/{svg})\n")
        n_maps = len({r["input"] for r in results[key]["rows"]})
        L.append("Winners per budget (lowest RMSE / highest SSIM among the blobs within the budget):\n")
        L.append("| budget [B] | best RMSE | runner-up | best SSIM |\n|---|---|---|---|")
        for b in budgets:
            vals = sorted((p[b]["rmse"], m) for m, p in pts.items() if b in p and p[b]["rmse"] is not None)
            ss = sorted(((p[b]["ssim"], m) for m, p in pts.items() if b in p and p[b]["ssim"] is not None), reverse=True)
            if not vals:
                continue
            ru = f"{vals[1][1]} {fmt(vals[1][0])}" if len(vals) > 1 else "–"
            L.append(f"| {b} | **{vals[0][1]}** {fmt(vals[0][0])} | {ru} | **{ss[0][1]}** {fmt(ss[0][0], 3)} |")
        L.append("")
        L.append("RMSE (geometric mean) by model and budget; the blob's mean size in bytes in parentheses:\n")
        L.append("| model | group | " + " | ".join(f"{b} B" for b in budgets) + " |")
        L.append("|---|---|" + "---|" * len(budgets))
        for m in sorted(pts, key=lambda m: (groups.get(m, ""), m)):
            cells = []
            for b in budgets:
                p = pts[m].get(b)
                star = "*" if p is not None and p.get("inputs", n_maps) < n_maps else ""
                cells.append("–" if p is None else f"{fmt(p['rmse'])}{star} ({fmt(p['bytes'], 5)})")
            L.append(f"| {m} | {groups.get(m, '')} | " + " | ".join(cells) + " |")
        L.append("")
        L.append("SSIM and speed at the largest budget each model reached:\n")
        L.append("| model | bytes | SSIM | encode [s] | decode [s] | lookup [ns] |\n|---|---|---|---|---|---|")
        for m in sorted(pts, key=lambda m: (groups.get(m, ""), m)):
            b = max(pts[m])
            p = pts[m][b]
            L.append(f"| {m} | {fmt(p['bytes'], 5)} | {fmt(p['ssim'], 3)} | {fmt(p['encode_s'], 3)} | "
                     f"{fmt(p['decode_s'], 3)} | {fmt(p['lookup_ns'], 3)} |")
        fails = [r for r in results[key]["rows"] if r["status"] in ("failed", "timeout")]
        if fails:
            L.append("\nFailed and timed-out rows:\n")
            for r in fails:
                L.append(f"- `{r['input']}` {r['spec']} {r['budget']} B: {r['status']}: {r.get('error', '')}")
        L.append("")
    text = "\n".join(L) + "\n"
    if preserved:
        text += "\n" + preserved
    open(a.out, "w").write(text)


if __name__ == "__main__":
    main()
