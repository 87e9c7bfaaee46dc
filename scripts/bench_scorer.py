#!/usr/bin/env python3
"""The scorer beside Python's onnxruntime: images and texts encoded per second by the bundled
room-CLIP model on 2 cores, for each backend of the Rust scorer (tract, ONNX Runtime through its
shared library) and for Python's onnxruntime running the same ONNX files, with the ratios.

    .venv/bin/python scripts/bench_scorer.py [--profile dev] [--rounds N]   # after scripts/setup.sh

The Rust side is the criterion bench `agent/benches/scorer.rs` (batches of 32, graph runs only:
preprocessing and tokenisation are measured apart); its estimates are read from
target/criterion. ONNX Runtime gets 2 intra-op threads in both languages; tract uses one.
"""

import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "roomclip"
BATCH = 32


class Python:
    """Python's onnxruntime on the same ONNX files, batch 32, with the session options the Rust
    scorer uses; each rate is measured like criterion's: 1 s of warm-up, then 4 s."""

    def __init__(self, threads: int = 2):
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = threads
        opts.inter_op_num_threads = 1
        self.img = ort.InferenceSession(str(MODEL / "image.onnx"), opts, providers=["CPUExecutionProvider"])
        self.txt = ort.InferenceSession(str(MODEL / "text.onnx"), opts, providers=["CPUExecutionProvider"])
        manifest = (MODEL / "model.toml").read_text()
        context = int(next(l for l in manifest.splitlines() if l.startswith("context_length")).split("=")[1])
        rng = np.random.default_rng(0)
        self.px = rng.standard_normal((BATCH, 3, 224, 224), dtype=np.float32)
        self.ids = rng.integers(2, 500, (BATCH, context), dtype=np.int64)
        self.mask = np.zeros((BATCH, context), dtype=np.int64)
        self.mask[:, :16] = 1

    def rate(self, what: str, warm_up: float = 1.0, seconds: float = 4.0) -> float:
        if what == "images":
            fn = lambda: self.img.run(["image_embeds"], {"pixel_values": self.px})
        else:
            fn = lambda: self.txt.run(["text_embeds"], {"input_ids": self.ids, "attention_mask": self.mask})
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < warm_up:
            fn()
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            fn()
            n += 1
        return n * BATCH / (time.perf_counter() - t0)


def rust_rate(backend: str, dylib: str, profile: str, what: str) -> float:
    """One criterion run of the scorer bench's `what` group on `backend`: per second."""
    env = dict(os.environ, SWPC_ORT_BACKEND=backend)
    if backend == "onnxruntime":
        env["ORT_DYLIB_PATH"] = dylib
    else:
        env.pop("ORT_DYLIB_PATH", None)
    target = Path(env.get("CARGO_TARGET_DIR", ROOT / "target"))
    subprocess.run(
        ["cargo", "bench", "--profile", profile, "-p", "agent", "--bench", "scorer", "--",
         "--noplot", "--exact", f"scorer/{what}/{backend}"],
        cwd=ROOT, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    est = json.loads((target / "criterion" / "scorer" / what / backend / "new" / "estimates.json").read_text())
    seconds = est["mean"]["point_estimate"] / 1e9
    per = 1 if what == "instruction_cached_floor" else BATCH
    return per / seconds


def arg(name: str, default: str) -> str:
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def main():
    # `--profile dev` reuses the test build (dependencies are optimised in the dev profile);
    # the default is cargo's bench profile (release).
    profile = arg("--profile", "bench")
    # This machine's speed drifts within seconds (both runtimes show the same two or three
    # rates, and switch between them), so a ratio of one Python run to one Rust run made a
    # minute apart measures the drift. Each round measures one thing in Rust and then the same
    # thing in Python at once, and the ratio of each such pair is kept; the figures printed are
    # medians over the rounds, with their range.
    rounds = int(arg("--rounds", "5"))
    dylib = str(Path(ort.__file__).parent / "capi" / f"libonnxruntime.so.{ort.__version__}")
    backends = ("onnxruntime", "tract")
    py = Python()
    rates = {(who, what): [] for who in ("python", *backends) for what in ("images", "texts")}
    ratios = {(b, what): [] for b in backends for what in ("images", "texts")}
    for _ in range(rounds):
        for backend in backends:
            for what in ("images", "texts"):
                r = rust_rate(backend, dylib, profile, what)
                p = py.rate(what)
                rates[(backend, what)].append(r)
                rates[("python", what)].append(p)
                ratios[(backend, what)].append(r / p)

    def med(xs):
        return statistics.median(xs)

    def span(xs, f="{:.0f}"):
        return f"{f.format(min(xs))} to {f.format(max(xs))}"

    print(f"{rounds} rounds; medians over the runs, with their range")
    print(f"{'runner':28} {'images/s':>24} {'texts/s':>24}")
    for who, name in [("python", "python onnxruntime " + ort.__version__),
                      ("onnxruntime", "rust onnxruntime"), ("tract", "rust tract")]:
        img, txt = rates[(who, "images")], rates[(who, "texts")]
        print(f"{name:28} {med(img):8.1f} ({span(img):>13}) {med(txt):8.1f} ({span(txt):>13})")
    print("ratio of each Rust run to the Python run right after it (median, range):")
    for backend in backends:
        img, txt = ratios[(backend, "images")], ratios[(backend, "texts")]
        print(f"  rust {backend}: images {med(img):.2f}x ({span(img, '{:.2f}')}), "
              f"texts {med(txt):.2f}x ({span(txt, '{:.2f}')})")
    for backend in backends:
        pre = rust_rate(backend, dylib, profile, "preprocess")
        one = rust_rate(backend, dylib, profile, "instruction_cached_floor")
        print(f"rust {backend}: preprocessing {pre:.1f} images/s; one instruction against a "
              f"cached 35-room floor {one:.1f}/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
