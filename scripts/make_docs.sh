#!/usr/bin/env bash
# Regenerates every file under docs/ from the code as it stands: the experiment on the bundled
# defaults (summary, figures and the tables of docs/results.md, timed for docs/performance.md),
# the same experiment under other [physics] settings (docs/physics.md), three room views and the
# map of the first generated floor, and the recorded episode shown in the README; the README's
# results block; and the bundled model's calibration (models/roomclip/calibration.json, the
# experiment's pooled calibration on the model's calibration floors, which `swpc episode` uses
# by default). Run it whenever results change (about six default runs' time):
#
#     scripts/make_docs.sh
#
# SWPC_DOCS_PHYSICS=0 leaves out the runs under other [physics] settings (five runs of the six)
# and leaves docs/physics.md as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
swpc=target/release/swpc
scene=runs/data/synth-s0-h0000

# The dataset first, so that the timed run measures the experiment alone.
if [ ! -f runs/data/swpc-dataset.json ]; then
  mkdir -p runs
  printf '[episodes]\nenabled = false\n' >runs/docs-warmup.toml
  "$swpc" experiment --config runs/docs-warmup.toml --out runs/docs-warmup --overwrite >/dev/null
fi
/usr/bin/time -v -o runs/experiment-time.txt "$swpc" experiment --overwrite

# The drives under other physics settings, each against the same floors and instructions.
physics=runs/physics
if [ "${SWPC_DOCS_PHYSICS:-1}" != 0 ]; then
rm -rf "$physics"
variant() {
  local name=$1 label=$2 toml=$3
  mkdir -p "$physics/$name"
  printf '%s\n' "$label" >"$physics/$name/label.txt"
  printf '%b' "$toml" >"$physics/$name/config.toml"
  /usr/bin/time -v -o "$physics/$name/time.txt" \
    "$swpc" experiment --config "$physics/$name/config.toml" --out "$physics/$name" >/dev/null
}
variant reference 'reference: `dt_s = 1/120`, `solver_iterations = 8`' '[physics]\ndt_s = 0.008333333333333333\nsolver_iterations = 8\n'
variant dt30 '`dt_s = 1/30`' '[physics]\ndt_s = 0.03333333333333333\n'
variant solver2 '`solver_iterations = 2`' '[physics]\nsolver_iterations = 2\n'
variant pgs1 '`pgs_iterations = 1`' '[physics]\npgs_iterations = 1\n'
fi
for fig in fig3a_success_vs_set_size fig3b_success_vs_help_rate coverage_vs_alpha coverage_by_setting fig4_qualitative \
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

# The tables of docs/ and the README's results block, from the runs above.
if [ "${SWPC_DOCS_PHYSICS:-1}" != 0 ]; then
  python3 scripts/docs_tables.py runs/experiment runs/experiment-time.txt "$physics"
else
  python3 scripts/docs_tables.py runs/experiment runs/experiment-time.txt
fi
