#!/usr/bin/env bash
# Regenerates docs/viewer_episode.png: the Rerun viewer's own screenshot of a real episode of the
# bundled defaults, rendered with no display (llvmpipe's Vulkan from mesa-vulkan-drivers).
#
#   cargo build --release && scripts/setup.sh && scripts/viewer_screenshot.sh [OUT.png]
#
# Steps: the first generated house (when runs/data lacks it), the README's episode recorded to
# runs/viewer/ep.rrd and ep.mcap with the bundled model's calibration, then `rerun --headless
# --screenshot-to`. SWPC names another binary; CALIBRATION another calibration.json.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/viewer_episode.png}
swpc=${SWPC:-target/release/swpc}
rerun=${RERUN:-.venv/bin/rerun}
work=runs/viewer
size=1280x800

for tool in "$swpc" "$rerun"; do
  if [ ! -x "$tool" ]; then
    echo "viewer_screenshot: $tool is missing (cargo build --release; scripts/setup.sh)" >&2
    exit 1
  fi
done
if [ ! -f /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] && [ ! -f /usr/share/vulkan/icd.d/lvp_icd.aarch64.json ]; then
  echo "viewer_screenshot: no llvmpipe Vulkan driver; install mesa-vulkan-drivers (scripts/setup.sh)" >&2
  exit 1
fi
mkdir -p "$work"
calibration=${CALIBRATION:-models/roomclip/calibration.json}
if [ ! -d runs/data/synth-s0-h0000 ]; then
  "$swpc" scenes generate --houses 1 --seed 0 --out runs/data >"$work/generate.log"
fi
"$swpc" episode --scene runs/data/synth-s0-h0000 --level 0 --target 4 --setting brief --seed 1 \
  --calibration "$calibration" --rrd "$work/ep.rrd" --mcap "$work/ep.mcap" >"$work/episode.json"
"$rerun" analytics disable >/dev/null 2>&1 || true
# The viewer writes the PNG and exits (RUST_LOG=error keeps its start-up notices off the
# picture); writing next to the destination and renaming keeps a
# failed run from leaving half an image under the final name.
tmp="$(dirname "$out")/.$(basename "$out").partial.png"
RUST_LOG=error "$rerun" --headless --port auto --window-size "$size" --screenshot-to "$tmp" "$work/ep.rrd" >"$work/viewer.log" 2>&1
mv "$tmp" "$out"
echo "wrote $out (episode: $work/episode.json, recordings: $work/ep.rrd, $work/ep.mcap)"
