#!/usr/bin/env bash
# sphc against image codecs at equal bytes (issue 8; docs/codecs.md): installs the codec tools
# from Debian bookworm (benchmark only, so not in install-deps.sh), builds sphc if needed, and runs
# scripts/codec_compare.py with the given arguments, e.g.
#   bash scripts/codec_compare.sh --markdown out/codecs.md --json out/codecs.json
#   bash scripts/codec_compare.sh --quick ../shared/data/hdr/pmndrs-apartment.exr
# SPHC=path/to/sphc uses that binary instead of build/cli/sphc.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  libavif-bin          # avifenc, avifdec
  libjxl-tools         # cjxl, djxl
  webp                 # cwebp, dwebp
  libjpeg-turbo-progs  # cjpeg, djpeg
  openimageio-tools    # oiiotool (also in install-deps.sh)
  python3
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "codec_compare: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

SPHC=${SPHC:-build/cli/sphc}
if [ ! -x "$SPHC" ]; then bash scripts/build.sh; fi
exec python3 scripts/codec_compare.py --sphc "$SPHC" "$@"
