#!/usr/bin/env bash
# Reproduces the survey's model comparison (Sec. 6.1 / 6.2, Fig. 22-25) with every family
# registered in this build, and writes docs/results.md with tables, plots (docs/results/*.svg)
# and a point-by-point check of the survey's conclusions (Sec. 6 and 8).
#
#   scripts/reproduce_survey.sh               # defaults below: one run, under 20 minutes on 2 cores
#   MAPS_PER_SET=4 ROW_TIMEOUT=120 MAX_TEXELS=0 scripts/reproduce_survey.sh   # closer to the survey, hours
#
# Environment: SPHC (the binary), DATA (../shared/data), MAPS_PER_SET (2), BUDGETS
# (64,256,1024,4096,16384), MIXTURE_BUDGETS (64,256,1024: the lobe fitters cost O(lobes x samples)
# per EM iteration, so larger mixtures would dominate the run), SETS (hdr ldr ndf), DOMAINS
# (sphere hemi), PRECISIONS (f32 q: q sweeps the families with a quantized form, reported as
# NAME@q), ROW_TIMEOUT (30: seconds of wall time per row, `sphc eval --row-timeout`; a row over
# it is reported as timed out), MAX_TEXELS (65536: inputs are halved by 2x2 box means until they
# have at most this many texels, `sphc eval --max-texels`; 0 keeps them as read), TIME_BUDGET
# (1080: seconds for all sweeps, `sphc eval --time-budget` per part with what is left; rows not
# started in time are reported as timed out, so the run ends within about 20 minutes even on a
# loaded machine), JOBS (2),
# NOTE (a remark printed in docs/results.md), RESULTS (docs/results.md: the report to write).
#
# The time cap: rows are mostly measurement (the spherical SSIM costs ~3.6 us per texel), so the
# run's time is about rows x texels; 6 x 512^2 LDR faces would cost ~6 s a row at full size.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SPHC=${SPHC:-}
if [[ -z "$SPHC" ]]; then
  for candidate in "$ROOT/build/cli/sphc" "$ROOT"/build-*/cli/sphc; do
    if [[ -x "$candidate" ]]; then SPHC=$candidate; break; fi
  done
fi
[[ -x "${SPHC:-}" ]] || { echo "no sphc binary: build it (scripts/build.sh) or set SPHC" >&2; exit 2; }
DATA=${DATA:-$ROOT/../shared/data}
[[ -d "$DATA" ]] || { echo "no data folder $DATA (set DATA)" >&2; exit 2; }
MAPS_PER_SET=${MAPS_PER_SET:-2}
BUDGETS=${BUDGETS:-64,256,1024,4096,16384}
MIXTURE_BUDGETS=${MIXTURE_BUDGETS:-64,256,1024}
SETS=${SETS:-hdr ldr ndf}
DOMAINS=${DOMAINS:-sphere hemi}
PRECISIONS=${PRECISIONS:-f32 q}
ROW_TIMEOUT=${ROW_TIMEOUT:-30}
TIME_BUDGET=${TIME_BUDGET:-1080}
MAX_TEXELS=${MAX_TEXELS:-65536}
JOBS=${JOBS:-2}
# RESULTS: the report to (re)write; its tables and plots go to results/ beside it. Its part from
# "## Against image codecs" on is hand-written and kept verbatim (scripts/survey_report.py).
RESULTS=${RESULTS:-$ROOT/docs/results.md}
OUT=$(dirname "$RESULTS")/results
mkdir -p "$OUT"
START=$(date +%s)
LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
# COMMIT: what the report names as the code that ran (default: HEAD, +uncommitted when tracked
# files differ from it; set it when the binary was built from another tree).
if [[ -z "${COMMIT:-}" ]]; then
  COMMIT=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
  if [[ -n "$(git -C "$ROOT" status --porcelain --untracked-files=no 2>/dev/null)" ]]; then COMMIT="$COMMIT+uncommitted"; fi
fi

"$SPHC" models --json > "$OUT/models.json"

# Every k-th entry of a data set (files and face folders, sorted), so that the subsample
# spreads over the set instead of taking its first few maps.
pick_maps() {
  local set=$1
  mapfile -t all < <(find "$DATA/$set" -mindepth 1 -maxdepth 1 \( -type d -o -name '*.exr' -o -name '*.hdr' -o -name '*.png' -o -name '*.jpg' \) | sort)
  local n=${#all[@]} count=$MAPS_PER_SET
  (( count > n )) && count=$n
  for ((i = 0; i < count; ++i)); do echo "${all[$(( i * n / count ))]}"; done
}

# Families of a domain: "fast" (grids, bases, wavelets) or "mixture" (survey Sec. 5); with "q",
# only those with a quantized form.
families() {
  python3 - "$OUT/models.json" "$1" "$2" "$3" <<'PY'
import json, sys
models, domain, group, precision = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3], sys.argv[4]
for m in models:
    if domain not in m["domains"] or (precision == "q" and not m.get("quantized", False)):
        continue
    mixture = m["survey_section"].startswith("5")
    if (group == "mixture") == mixture:
        print(m["name"])
PY
}

run_part() {  # set domain group budgets precision -> docs/results/<set>-<domain>-<precision>-<group>.json
  local set=$1 domain=$2 group=$3 budgets=$4 precision=$5
  local -a flags=()
  for f in $(families "$domain" "$group" "$precision"); do flags+=(-m "$f"); done
  [[ ${#flags[@]} -gt 0 ]] || return 0
  mapfile -t maps < <(pick_maps "$set")
  echo "== $(date -u +%T) $set $domain $precision $group: ${#maps[@]} maps, $(( ${#flags[@]} / 2 )) families, budgets $budgets" >&2
  # A failed or timed-out row is reported and recorded; the run goes on (exit 1 is expected then).
  local left=$(( TIME_BUDGET - ($(date +%s) - START) ))
  (( left < 1 )) && left=1  # the rows are still listed, as not started
  "$SPHC" eval "${maps[@]}" "${flags[@]}" -b "$budgets" --domain "$domain" --precision "$precision" --jobs "$JOBS" \
    --row-timeout "$ROW_TIMEOUT" --time-budget "$left" --max-texels "$MAX_TEXELS" --lookup-directions 2048 \
    --json "$OUT/$set-$domain-$precision-$group.json" || true
}

# The survey's own setting first (f32 on the sphere, then the hemisphere), the quantized forms
# after: if the time budget runs out, what is left out is the least central part.
for precision in $PRECISIONS; do
  for domain in $DOMAINS; do
    for set in $SETS; do
      run_part "$set" "$domain" fast "$BUDGETS" "$precision"
      run_part "$set" "$domain" mixture "$MIXTURE_BUDGETS" "$precision"
    done
  done
done

reports=()
for set in $SETS; do
  for domain in $DOMAINS; do
    for precision in $PRECISIONS; do
      merge=()
      for part in fast mixture; do
        [[ -f "$OUT/$set-$domain-$precision-$part.json" ]] && merge+=(--merge "$OUT/$set-$domain-$precision-$part.json")
      done
      [[ ${#merge[@]} -gt 0 ]] || continue
      # f32 keeps the survey's names (<set>-<domain>.json); other precisions get a suffix.
      name="$set-$domain"
      [[ "$precision" == f32 ]] || name="$name-$precision"
      "$SPHC" eval "${merge[@]}" --domain "$domain" --precision "$precision" --json "$OUT/$name.json" \
        --plot "$OUT/$name.svg" || true
      rm -f "$OUT/$set-$domain-$precision-fast.json" "$OUT/$set-$domain-$precision-mixture.json"
      reports+=("$OUT/$name.json")
    done
  done
done

SECONDS_USED=$(( $(date +%s) - START ))
times > "$OUT/.times"  # in this shell (a command substitution would be a fresh child): the children's CPU
CPU_TIMES=$(tail -1 "$OUT/.times")
rm -f "$OUT/.times"
python3 "$ROOT/scripts/survey_report.py" --models "$OUT/models.json" --seconds "$SECONDS_USED" \
  --maps-per-set "$MAPS_PER_SET" --budgets "$BUDGETS" --mixture-budgets "$MIXTURE_BUDGETS" \
  --row-timeout "$ROW_TIMEOUT" --max-texels "$MAX_TEXELS" --commit "$COMMIT" \
  --load "start $LOAD_START, end $(cut -d' ' -f1-3 /proc/loadavg)" --cpu "$CPU_TIMES" \
  --note "${NOTE:-}" --out "$RESULTS" "${reports[@]}"
echo "wrote $RESULTS and $OUT/ in ${SECONDS_USED} s (commit $COMMIT)" >&2
