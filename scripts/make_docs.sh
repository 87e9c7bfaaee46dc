#!/usr/bin/env bash
# Regenerates every file under docs/ from the code as it stands: the experiment on the bundled
# defaults (summary and figures), three room views and the map of the first generated floor, and
# the recorded episode shown in the README. Run it whenever results change:
#
#     scripts/make_docs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
swpc=target/release/swpc
scene=runs/data/synth-s0-h0000

"$swpc" experiment
for fig in fig3a_success_vs_set_size fig3b_success_vs_help_rate coverage_vs_alpha fig4_qualitative; do
  cp "runs/experiment/$fig.png" "docs/$fig.png"
done
cp runs/experiment/summary.txt docs/experiment_summary.txt

# A living room, a bedroom and a bathroom of the first floor, and its map.
for region in 2 4 6; do
  "$swpc" render --scene "$scene" --level 0 --region "$region" --out "docs/view_region$region.png"
done
"$swpc" render --scene "$scene" --level 0 --map --out docs/floor_map.png

# The Rerun viewer's own screenshot of the README's episode, on the experiment's calibration.
scripts/setup.sh
CALIBRATION=runs/experiment/calibration.json scripts/viewer_screenshot.sh docs/viewer_episode.png
