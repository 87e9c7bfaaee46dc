#!/usr/bin/env bash
# Regenerates every file under docs/ from the code as it stands: the experiment on the bundled
# defaults (summary and figures), three room views and the map of the first generated floor, and
# the recorded episode shown in the README; and the bundled model's calibration
# (models/roomclip/calibration.json, the experiment's pooled calibration on the model's
# calibration floors, which `swpc episode` uses by default). Run it whenever results change:
#
#     scripts/make_docs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
swpc=target/release/swpc
scene=runs/data/synth-s0-h0000

"$swpc" experiment
for fig in fig3a_success_vs_set_size fig3b_success_vs_help_rate coverage_vs_alpha fig4_qualitative \
  fig3a_embodied_task_success_vs_set_size fig3b_embodied_task_success_vs_help_rate; do
  cp "runs/experiment/$fig.png" "docs/$fig.png"
done
cp runs/experiment/summary.txt docs/experiment_summary.txt
# The calibration the agent uses (every setting pooled), without the per-setting diagnostic.
python3 - <<'PY'
import json, os
c = json.load(open("runs/experiment/calibration.json"))
c.pop("per_setting", None)
tmp = "models/roomclip/.calibration.json.partial"
with open(tmp, "w") as f:
    json.dump(c, f, separators=(",", ":"))
    f.write("\n")
os.replace(tmp, "models/roomclip/calibration.json")
PY

# A living room, a bedroom and a bathroom of the first floor, and its map.
for region in 2 4 6; do
  "$swpc" render --scene "$scene" --level 0 --region "$region" --out "docs/view_region$region.png"
done
"$swpc" render --scene "$scene" --level 0 --map --out docs/floor_map.png

# The Rerun viewer's own screenshot of the README's episode, on the bundled calibration.
scripts/setup.sh
CALIBRATION=models/roomclip/calibration.json scripts/viewer_screenshot.sh docs/viewer_episode.png
