#!/usr/bin/env python3
"""Draws the training curve of a `train.py` run from its `metrics.json`: the training loss, and
top-1 on the validation floors in both wording families per setting, against training minutes.

    /work/train-venv/bin/python models/train/plot_curve.py models/roomclip/metrics.json \\
        models/roomclip/training_curve.png

Needs matplotlib.
"""

import argparse
import json
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SETTINGS = ("detailed", "brief", "ambiguous")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("metrics", type=Path)
    ap.add_argument("out", type=Path)
    args = ap.parse_args()
    m = json.loads(args.metrics.read_text())
    hist = m["history"]
    fig, (ax_loss, ax_val) = plt.subplots(1, 2, figsize=(11, 4.2))
    xs = [h["minutes"] for h in hist if h.get("loss") is not None]
    ax_loss.plot(xs, [h["loss"] for h in hist if h.get("loss") is not None], color="black")
    ax_loss.set_xlabel("training minutes (2 CPU threads)")
    ax_loss.set_ylabel("training loss")
    ax_loss.set_title(f"loss ({m['train_rooms']} rooms of {m['train_floors']} floors)")
    ax_loss.grid(alpha=0.3)
    evals = [h for h in hist if "val" in h]
    colours = {"detailed": "tab:blue", "brief": "tab:orange", "ambiguous": "tab:green"}
    for wording, style in (("training", "--"), ("evaluation", "-")):
        for s in SETTINGS:
            ys = [h["val"][wording][s]["top1"] for h in evals if s in h["val"][wording]]
            ax_val.plot([h["minutes"] for h in evals][: len(ys)], ys, style, color=colours[s],
                        label=f"{wording} wording, {s}")
    ax_val.set_xlabel("training minutes (2 CPU threads)")
    ax_val.set_ylabel("top-1 among the floor's rooms")
    ax_val.set_title("validation floors (learned logit scale)")
    ax_val.set_ylim(0, 1)
    ax_val.grid(alpha=0.3)
    ax_val.legend(fontsize=7, loc="upper left", ncol=2)
    fig.tight_layout()
    tmp = args.out.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
