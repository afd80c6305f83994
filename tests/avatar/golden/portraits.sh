#!/usr/bin/env bash
# Makes the three portrait rigs the golden test draws (golden_test.cpp,
# PortraitGolden): every organ and every colour the photo could set is set
# by hand, so the rigs depend on the organ library alone (the photo only
# has to have a face). Run after an organ library change, then regenerate
# the PNGs (see golden_test.cpp) and look at them.
#
#   bash tests/avatar/golden/portraits.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/../../.."
exe="${1:-build}/daemon/toonface"
photo="${TOONFACE_DATA:-../shared/data}/landmarks/afw/1051618982_1.jpg"
[ -f "$photo" ] || { echo "portraits.sh: $photo not found (set TOONFACE_DATA)" >&2; exit 1; }
colours() {  # SKIN HAIR LIPS IRIS: every colour a photo sets, and its shades
  echo --set skin_colour="$1" --set skin_shade_colour="$1" --set hair_colour="$2" \
    --set hair_light_colour="$2" --set hair_ink_colour="#2a1a12" --set brows_colour="$2" \
    --set lips_colour="$3" --set mouth_colour="$3" --set iris_colour="$4" \
    --set iris_dark_colour="$4" --set iris_light_colour="$4"
}
make() {  # NAME ORGANS... (face eyes brows nose mouth hair beard glasses) -- COLOURS
  local name=$1 sets=()
  shift
  for class in face eyes brows nose mouth hair beard glasses; do
    sets+=(--set "$class=$1")
    shift
  done
  # shellcheck disable=SC2046 # colours: words
  "$exe" portrait "$photo" --out "tests/avatar/golden/$name.json" "${sets[@]}" $(colours "$@") \
    2>/dev/null
}
make portrait_bob oval big soft_arch button medium bob_fringe none none "#ffddbd" "#683e28" "#b04050" "#4a84c4"
make portrait_beard square small straight broad_long wide short full none "#c68c64" "#2a2220" "#8a3440" "#5a3a20"
make portrait_glasses long almond high_arch long_narrow thin long_wavy none rectangular "#f2c8a8" "#d8b060" "#c05060" "#3a8050"
echo "portraits.sh: wrote tests/avatar/golden/portrait_{bob,beard,glasses}.json"
