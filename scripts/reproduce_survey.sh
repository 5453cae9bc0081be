#!/usr/bin/env bash
# Reproduces the survey's model comparison (Sec. 6.1 / 6.2, Fig. 22-25) with every family
# registered in this build, and writes docs/results.md with tables, plots (docs/results/*.svg)
# and a point-by-point check of the survey's conclusions (Sec. 6 and 8).
#
#   scripts/reproduce_survey.sh               # defaults below, about 20 minutes on 2 idle cores
#   MAPS_PER_SET=2 JOBS=2 scripts/reproduce_survey.sh
#
# Environment: SPHC (the binary), DATA (../shared/data), MAPS_PER_SET (4), BUDGETS
# (64,256,1024,4096,16384), MIXTURE_BUDGETS (64,256,1024: the lobe fitters cost O(lobes x samples)
# per EM iteration, so larger mixtures would dominate the run), SETS (hdr ldr ndf), DOMAINS
# (sphere hemi), JOBS (2), NOTE (a remark printed in docs/results.md).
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
MAPS_PER_SET=${MAPS_PER_SET:-4}
BUDGETS=${BUDGETS:-64,256,1024,4096,16384}
MIXTURE_BUDGETS=${MIXTURE_BUDGETS:-64,256,1024}
SETS=${SETS:-hdr ldr ndf}
DOMAINS=${DOMAINS:-sphere hemi}
JOBS=${JOBS:-2}
OUT=$ROOT/docs/results
mkdir -p "$OUT"
START=$(date +%s)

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

# Families of a domain: "fast" (grids, bases, wavelets) or "mixture" (survey Sec. 5).
families() {
  python3 - "$OUT/models.json" "$1" "$2" <<'PY'
import json, sys
models, domain, group = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
for m in models:
    if domain not in m["domains"]:
        continue
    mixture = m["survey_section"].startswith("5")
    if (group == "mixture") == mixture:
        print(m["name"])
PY
}

run_part() {  # set domain group budgets -> docs/results/<set>-<domain>-<group>.json
  local set=$1 domain=$2 group=$3 budgets=$4
  local -a flags=()
  for f in $(families "$domain" "$group"); do flags+=(-m "$f"); done
  [[ ${#flags[@]} -gt 0 ]] || return 0
  mapfile -t maps < <(pick_maps "$set")
  echo "== $set $domain $group: ${#maps[@]} maps, ${#flags[@]} / 2 families, budgets $budgets" >&2
  # A failed row is reported and recorded; the run goes on (exit 1 is expected then).
  "$SPHC" eval "${maps[@]}" "${flags[@]}" -b "$budgets" --domain "$domain" --jobs "$JOBS" \
    --lookup-directions 2048 --json "$OUT/$set-$domain-$group.json" || true
}

reports=()
for set in $SETS; do
  for domain in $DOMAINS; do
    run_part "$set" "$domain" fast "$BUDGETS"
    run_part "$set" "$domain" mixture "$MIXTURE_BUDGETS"
    merge=()
    for part in fast mixture; do
      [[ -f "$OUT/$set-$domain-$part.json" ]] && merge+=(--merge "$OUT/$set-$domain-$part.json")
    done
    [[ ${#merge[@]} -gt 0 ]] || continue
    "$SPHC" eval "${merge[@]}" --domain "$domain" --json "$OUT/$set-$domain.json" --plot "$OUT/$set-$domain.svg" || true
    rm -f "$OUT/$set-$domain-fast.json" "$OUT/$set-$domain-mixture.json"
    reports+=("$OUT/$set-$domain.json")
  done
done

SECONDS_USED=$(( $(date +%s) - START ))
python3 "$ROOT/scripts/survey_report.py" --models "$OUT/models.json" --seconds "$SECONDS_USED" \
  --maps-per-set "$MAPS_PER_SET" --budgets "$BUDGETS" --mixture-budgets "$MIXTURE_BUDGETS" \
  --note "${NOTE:-}" --out "$ROOT/docs/results.md" "${reports[@]}"
echo "wrote docs/results.md and docs/results/ in ${SECONDS_USED} s" >&2
