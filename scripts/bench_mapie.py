#!/usr/bin/env python3
"""Runs `swpc conformal` side by side with MAPIE 1.x on the same score matrices.

It draws calibration and test probability matrices with numpy (a fixed number of rooms K,
because MAPIE needs a classifier with fixed classes), writes them as the JSON Lines that
`swpc conformal` reads, runs the release binary, and gives MAPIE the same matrices through a
prefit "classifier" whose predict_proba returns its input. It prints how many test sets agree
with MAPIE's LAC and APS sets, with a plain numpy reference of the textbook formulas, and the
speed ratio.

Usage (MAPIE lives in its own environment, see scripts/requirements-bench.txt):

    cargo build --release -p swpc
    /tmp/mapie-venv/bin/python scripts/bench_mapie.py [--n-calib 1000] [--n-test 1500] [--rooms 35]

Why sets can differ:
- LAC: MAPIE's q_hat is the same order statistic (np.quantile at level ceil((n+1)(1-alpha))/n,
  method "lower"), but it keeps a room when (1 - p) - q_hat <= 1e-8, where swpc keeps it when
  1 - p <= q_hat exactly; rooms within 1e-8 above the threshold are counted and reported.
  MAPIE also computes ceil((n+1)(1-alpha)) without guarding against floating error, which
  matters only when (n+1)(1-alpha) is a whole number.
- APS: MAPIE always randomises the calibration scores (cumulative mass minus u times the label's
  probability), even when its sets are not randomised (include_last_label=True), so its q_hat is
  lower than that of the non-randomised score (the cumulative mass through the label) that swpc
  and the textbook use; its sets are then smaller or equal. Randomised APS cannot agree set by
  set (different random streams); its coverage and mean size are compared instead.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin

from mapie.classification import SplitConformalClassifier

ROOT = Path(__file__).resolve().parent.parent


class PrefitProbabilities(ClassifierMixin, BaseEstimator):
    """A fitted classifier over K classes whose features are its probabilities."""

    def __init__(self, n_classes: int = 2):
        self.n_classes = n_classes

    def fit(self, X, y=None):
        self.classes_ = np.arange(self.n_classes)
        return self

    def predict_proba(self, X):
        return np.asarray(X, dtype=np.float64)

    def predict(self, X):
        return np.argmax(np.asarray(X), axis=1)


def draw(rng: np.random.Generator, n: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Softmax rows of a miscalibrated scorer, labels from a flatter truth."""
    logits = rng.normal(size=(n, k)) * 2.5
    probs = np.exp(logits - logits.max(axis=1, keepdims=True))
    probs /= probs.sum(axis=1, keepdims=True)
    truth = np.exp(0.6 * (logits - logits.max(axis=1, keepdims=True)))
    truth /= truth.sum(axis=1, keepdims=True)
    u = rng.random(n)[:, None]
    labels = (truth.cumsum(axis=1) < u).sum(axis=1)
    return probs, np.minimum(labels, k - 1)


def write_jsonl(path: Path, probs: np.ndarray, labels: np.ndarray | None) -> None:
    with open(path, "w") as f:
        for i, row in enumerate(probs):
            line = {"probs": row.tolist()}
            if labels is not None:
                line["label"] = int(labels[i])
            # Python writes the shortest repr that round-trips, so both sides read the same f64.
            f.write(json.dumps(line) + "\n")


def run_swpc(binary: Path, calib: Path, test: Path, alpha: float, method: str, extra=()) -> tuple[dict, float]:
    cmd = [str(binary), "conformal", "--calib", str(calib), "--test", str(test),
           "--alpha", repr(alpha), "--method", method, "--json", *extra]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout), time.perf_counter() - t0


def mapie_sets(score: str, alpha: float, Xc, yc, Xt, include_last_label=None, seed=0):
    k = Xc.shape[1]
    clf = PrefitProbabilities(k).fit(Xc, yc)
    t0 = time.perf_counter()
    m = SplitConformalClassifier(estimator=clf, confidence_level=1 - alpha,
                                 conformity_score=score, prefit=True, random_state=seed)
    m.conformalize(Xc, yc)
    params = None if include_last_label is None else {"include_last_label": include_last_label}
    _, sets = m.predict_set(Xt, conformity_score_params=params)
    elapsed = time.perf_counter() - t0
    qhat = float(np.ravel(m._mapie_classifier.conformity_score_function_.quantiles_)[0])
    return sets[:, :, 0], qhat, elapsed


def read_jsonl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    rows = [json.loads(line) for line in open(path) if line.strip()]
    return (np.array([r["probs"] for r in rows], dtype=np.float64),
            np.array([r["label"] for r in rows], dtype=np.int64))


def mapie_from_files(score: str, alpha: float, calib: Path, test: Path, include_last_label=None):
    """MAPIE end to end as swpc runs: read both files, calibrate, form the sets."""
    t0 = time.perf_counter()
    Xc, yc = read_jsonl(calib)
    Xt, _ = read_jsonl(test)
    sets, _, _ = mapie_sets(score, alpha, Xc, yc, Xt, include_last_label)
    return sets, time.perf_counter() - t0


def exact_rank(n: int, alpha: float) -> int:
    x = (n + 1) * (1 - alpha)
    return min(n + 1, max(0, math.ceil(x - 4 * sys.float_info.epsilon * (n + 1))))


def reference_lac(Xc, yc, Xt, alpha):
    scores = np.sort(1.0 - Xc[np.arange(len(yc)), yc])
    k = exact_rank(len(scores), alpha)
    q = -np.inf if k == 0 else (np.inf if k > len(scores) else scores[k - 1])
    return (1.0 - Xt) <= q, q


def ranked(X):
    # Descending probability, ties by ascending index (a stable sort of -p).
    order = np.argsort(-X, axis=1, kind="stable")
    p_sorted = np.take_along_axis(X, order, axis=1)
    # Sequential sums, in rank order, as swpc adds them.
    through = np.cumsum(p_sorted, axis=1)
    before = np.zeros_like(through)
    before[:, 1:] = through[:, :-1]
    return order, before, through


def reference_aps(Xc, yc, Xt, alpha):
    order, _, through = ranked(Xc)
    rank = np.argmax(order == yc[:, None], axis=1)
    scores = np.sort(through[np.arange(len(yc)), rank])
    k = exact_rank(len(scores), alpha)
    q = -np.inf if k == 0 else (np.inf if k > len(scores) else scores[k - 1])
    order_t, before_t, through_t = ranked(Xt)
    keep_sorted = (before_t < q) | (through_t <= q)
    keep = np.zeros_like(keep_sorted)
    np.put_along_axis(keep, order_t, keep_sorted, axis=1)
    return keep, q


def as_sets(mask: np.ndarray) -> list[frozenset]:
    return [frozenset(np.flatnonzero(r).tolist()) for r in mask]


def agreement(ours: list, theirs: list[frozenset]) -> int:
    return sum(frozenset(a) == b for a, b in zip(ours, theirs))


def best_of(repeats, fn):
    times, result = [], None
    for _ in range(repeats):
        result = fn()
        times.append(result[-1])
    return result, min(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n-calib", type=int, default=1000)
    ap.add_argument("--n-test", type=int, default=1500)
    ap.add_argument("--rooms", type=int, default=35)
    ap.add_argument("--alphas", type=float, nargs="+", default=[0.05, 0.1, 0.2, 0.5])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=5, help="timing repeats (best is kept)")
    ap.add_argument("--swpc", type=Path, default=ROOT / "target" / "release" / "swpc")
    args = ap.parse_args()
    if not args.swpc.exists():
        print(f"{args.swpc} not found: build it with `cargo build --release -p swpc`", file=sys.stderr)
        return 2

    rng = np.random.default_rng(args.seed)
    Xc, yc = draw(rng, args.n_calib, args.rooms)
    Xt, yt = draw(rng, args.n_test, args.rooms)
    print(f"n_calib {args.n_calib}, n_test {args.n_test}, K {args.rooms} rooms, seed {args.seed}")

    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        calib, test = Path(tmp) / "calib.jsonl", Path(tmp) / "test.jsonl"
        write_jsonl(calib, Xc, yc)
        write_jsonl(test, Xt, yt)
        n = args.n_test
        for alpha in args.alphas:
            print(f"\nalpha {alpha}")
            # LAC
            (ours, t_ours) = best_of(args.repeats, lambda: run_swpc(args.swpc, calib, test, alpha, "lac"))
            ours, _ = ours
            (theirs, q_m, _), t_m = best_of(args.repeats, lambda: mapie_sets("lac", alpha, Xc, yc, Xt))
            ref, q_ref = reference_lac(Xc, yc, Xt, alpha)
            near = int(np.sum(((1.0 - Xt) - q_ref > 0) & ((1.0 - Xt) - q_ref <= 1e-8)))
            a_m = agreement(ours["sets"], as_sets(theirs))
            a_r = agreement(ours["sets"], as_sets(ref))
            print(f"  LAC  q_hat swpc {ours['qhat']:.17g} mapie {q_m:.17g} (k = {ours['k']})")
            print(f"  LAC  sets agreeing: mapie {a_m}/{n}, numpy reference {a_r}/{n}; "
                  f"rooms within 1e-8 above q_hat: {near}")
            print(f"  LAC  coverage swpc {ours['coverage']:.4f}, avg size {ours['avg_set_size']:.3f}")
            _, t_mf = best_of(args.repeats, lambda: mapie_from_files("lac", alpha, calib, test))
            print(f"  LAC  time swpc {t_ours * 1e3:.1f} ms (process, files in, JSON out); mapie "
                  f"{t_mf * 1e3:.1f} ms from the files (ratio mapie/swpc {t_mf / t_ours:.2f}), "
                  f"{t_m * 1e3:.1f} ms from arrays in memory ({t_m / t_ours:.2f})")
            failures += a_r != n
            # APS, not randomised
            (ours, t_ours) = best_of(args.repeats, lambda: run_swpc(args.swpc, calib, test, alpha, "aps"))
            ours, _ = ours
            (theirs, q_m, _), t_m = best_of(
                args.repeats, lambda: mapie_sets("aps", alpha, Xc, yc, Xt, include_last_label=True))
            ref, q_ref = reference_aps(Xc, yc, Xt, alpha)
            th = as_sets(theirs)
            a_m = agreement(ours["sets"], th)
            a_r = agreement(ours["sets"], as_sets(ref))
            larger = sum(len(a) > len(b) for a, b in zip(ours["sets"], th))
            print(f"  APS  q_hat swpc {ours['qhat']:.6f} (through-mass score), mapie {q_m:.6f} "
                  f"(randomised score)")
            print(f"  APS  sets agreeing: mapie {a_m}/{n} (swpc larger in {larger}), "
                  f"numpy reference {a_r}/{n}")
            _, t_mf = best_of(
                args.repeats, lambda: mapie_from_files("aps", alpha, calib, test, True))
            print(f"  APS  time swpc {t_ours * 1e3:.1f} ms; mapie {t_mf * 1e3:.1f} ms from the "
                  f"files ({t_mf / t_ours:.2f}), {t_m * 1e3:.1f} ms in memory ({t_m / t_ours:.2f})")
            failures += a_r != n
            # APS, randomised: distributions only.
            ours, _ = run_swpc(args.swpc, calib, test, alpha, "aps", ["--randomized", "--seed", str(args.seed)])
            theirs, _, _ = mapie_sets("aps", alpha, Xc, yc, Xt, include_last_label="randomized",
                                      seed=args.seed)
            cov_m = float(np.mean(theirs[np.arange(n), yt]))
            size_m = float(np.mean(theirs.sum(axis=1)))
            print(f"  APS randomised: coverage swpc {ours['coverage']:.4f} mapie {cov_m:.4f}; "
                  f"avg size swpc {ours['avg_set_size']:.3f} mapie {size_m:.3f}")
    if failures:
        print(f"\n{failures} comparisons with the numpy reference disagreed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
