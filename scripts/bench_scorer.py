#!/usr/bin/env python3
"""The scorer beside Python's onnxruntime: images and texts encoded per second by the bundled
room-CLIP model on 2 cores, for each backend of the Rust scorer (tract, ONNX Runtime through its
shared library) and for Python's onnxruntime running the same ONNX files, with the ratios.

    .venv/bin/python scripts/bench_scorer.py [--profile dev]   # after scripts/setup.sh

The Rust side is the criterion bench `agent/benches/scorer.rs` (batches of 32, graph runs only:
preprocessing and tokenisation are measured apart); its estimates are read from
target/criterion. ONNX Runtime gets 2 intra-op threads in both languages; tract uses one.
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "roomclip"
BATCH = 32


def python_rates(threads: int = 2, seconds: float = 4.0):
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = threads
    opts.inter_op_num_threads = 1
    img = ort.InferenceSession(str(MODEL / "image.onnx"), opts, providers=["CPUExecutionProvider"])
    txt = ort.InferenceSession(str(MODEL / "text.onnx"), opts, providers=["CPUExecutionProvider"])
    manifest = (MODEL / "model.toml").read_text()
    context = int(next(l for l in manifest.splitlines() if l.startswith("context_length")).split("=")[1])
    rng = np.random.default_rng(0)
    px = rng.standard_normal((BATCH, 3, 224, 224), dtype=np.float32)
    ids = rng.integers(2, 500, (BATCH, context), dtype=np.int64)
    mask = np.zeros((BATCH, context), dtype=np.int64)
    mask[:, :16] = 1

    def rate(fn):
        fn()
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            fn()
            n += 1
        return n * BATCH / (time.perf_counter() - t0)

    return {
        "images": rate(lambda: img.run(["image_embeds"], {"pixel_values": px})),
        "texts": rate(lambda: txt.run(["text_embeds"], {"input_ids": ids, "attention_mask": mask})),
    }


def rust_rates(backend: str, dylib: str, profile: str):
    env = dict(os.environ, SWPC_ORT_BACKEND=backend)
    if backend == "onnxruntime":
        env["ORT_DYLIB_PATH"] = dylib
    else:
        env.pop("ORT_DYLIB_PATH", None)
    target = Path(env.get("CARGO_TARGET_DIR", ROOT / "target"))
    subprocess.run(
        ["cargo", "bench", "--profile", profile, "-p", "agent", "--bench", "scorer", "--", "--noplot"],
        cwd=ROOT, env=env, check=True, stdout=subprocess.DEVNULL,
    )
    out = {}
    for what in ("images", "texts", "preprocess", "instruction_cached_floor"):
        est = json.loads((target / "criterion" / "scorer" / what / backend / "new" / "estimates.json").read_text())
        seconds = est["mean"]["point_estimate"] / 1e9
        per = 1 if what == "instruction_cached_floor" else BATCH
        out[what] = per / seconds
    return out


def main():
    # `--profile dev` reuses the test build (dependencies are optimised in the dev profile);
    # the default is cargo's bench profile (release).
    profile = sys.argv[sys.argv.index("--profile") + 1] if "--profile" in sys.argv else "bench"
    dylib = str(Path(ort.__file__).parent / "capi" / f"libonnxruntime.so.{ort.__version__}")
    py = python_rates()
    rows = [("python onnxruntime " + ort.__version__, py)]
    for backend in ("onnxruntime", "tract"):
        rows.append((f"rust {backend}", rust_rates(backend, dylib, profile)))
    print(f"{'runner':32} {'images/s':>10} {'texts/s':>10} {'img ratio':>10} {'txt ratio':>10}")
    for name, r in rows:
        print(f"{name:32} {r['images']:10.1f} {r['texts']:10.1f} "
              f"{r['images'] / py['images']:10.2f} {r['texts'] / py['texts']:10.2f}")
    for name, r in rows[1:]:
        print(f"{name}: preprocessing {r['preprocess']:.1f} images/s; one instruction against a "
              f"cached 35-room floor {r['instruction_cached_floor']:.1f}/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
