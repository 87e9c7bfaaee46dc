#!/usr/bin/env python3
"""Writes the tables of docs/ and the README's results block from a run, so that no figure is
copied by hand. Called by scripts/make_docs.sh after the runs it makes:

    scripts/docs_tables.py RUN_DIR TIME_FILE [PHYSICS_DIR]

RUN_DIR is the default experiment's folder (results.json, summary.txt, episodes.jsonl);
TIME_FILE the output of `/usr/bin/time -v` around that run; PHYSICS_DIR, when given, holds one
folder per [physics] variant (each with its results.json, episodes.jsonl and time.txt).

Writes docs/results.md, docs/performance.md, docs/physics.md (with PHYSICS_DIR), and the block
between `<!-- results:begin -->` and `<!-- results:end -->` in README.md. Each file is written
whole (a temporary beside it, then a rename).
"""

import json
import os
import platform
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# The contenders in table order, with their labels (`experiment::Contender::label`); a name the
# run did not produce is skipped.
ORDER = [
    ("lac-plus1", "paper's rule (LAC + 1)"),
    ("lac", "LAC"),
    ("lac-nonempty", "LAC, never empty"),
    ("aps", "APS"),
    ("raps", "RAPS"),
    ("lac-plus1-by-detail", "paper's rule, calibrated by detail"),
    ("ask-when-unsure", "ask when unsure (risk control)"),
    ("ask-when-unsure-by-detail", "ask when unsure, calibrated by detail"),
    ("simple-set", "Simple Set"),
    ("no-help", "No Help"),
    ("top-k", "top-k"),
    ("prompt-set", "Prompt Set"),
    ("binary-set", "Binary Set"),
]


def write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.partial")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def pct(x) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def no_point(x) -> str:
    """A best success within an operating window: 'no point' when the method has none there."""
    return "no point" if x is None else pct(x)


def timing(path: Path) -> dict:
    """Wall, user and system seconds and peak memory of a `/usr/bin/time -v` output."""
    out = {}
    if not path.is_file():
        return out
    for line in path.read_text().splitlines():
        line = line.strip()
        if line.startswith("User time (seconds):"):
            out["user_s"] = float(line.split(":")[-1])
        elif line.startswith("System time (seconds):"):
            out["sys_s"] = float(line.split(":")[-1])
        elif line.startswith("Maximum resident set size (kbytes):"):
            out["peak_mb"] = int(line.split(":")[-1]) / 1024
        elif line.startswith("Elapsed (wall clock) time"):
            clock = line.split("):")[-1].strip().split(":")
            secs = 0.0
            for part in clock:
                secs = secs * 60 + float(part)
            out["wall_s"] = secs
    return out


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def recognition_rows(r: dict) -> list:
    avg = r["settings"].get("average", {})
    c = r["comparisons"]
    cov = r.get("diagnostics", {}).get("coverage", {})
    rows = []
    for name, label in ORDER:
        m = avg.get(name)
        if m is None:
            continue
        if m.get("status") != "ok":
            rows.append(f"| {label} | not run: {m.get('reason', '')} | | | | |")
            continue
        resplit = cov.get(name, {}).get("floor_resplits")
        resplit = f"{pct(resplit['mean'])} +- {pct(resplit['sd'])}" if resplit else "-"
        rows.append(
            f"| {label} | {no_point(c['success_at_help_rate_0_15'].get(name, m['success'] if m['help_rate'] <= 0.15 else None))} "
            f"| {no_point(c['success_at_normalized_size_0_13'].get(name, m['success'] if m['normalized_set_size'] <= 0.13 else None))} "
            f"| {pct(m['coverage'])} | {resplit} | {m['avg_set_size']:.1f} |"
        )
    return rows


def embodied_rows(r: dict) -> list:
    e = r.get("embodied") or {}
    at = e.get("at_alpha", {})
    rows = []
    for name, label in ORDER:
        row = at.get(name)
        if row is None:
            continue
        rows.append(
            f"| {label} | {pct(row['task_success'])} | {pct(row['collision_free_task_success'])} "
            f"| {row['spl']:.3f} | {row['questions_per_instruction']:.2f} "
            f"| {row['options_per_instruction']:.1f} "
            f"| {no_point(e.get('task_success_at_help_rate_0_15', {}).get(name))} "
            f"| {no_point(e.get('task_success_at_normalized_size_0_13', {}).get(name))} |"
        )
    return rows


def strategy_rows(r: dict) -> list:
    e = r.get("embodied") or {}
    rows = []
    for name, row in sorted((e.get("strategies") or {}).items()):
        rows.append(
            f"| {name} | {pct(row['recognition_when_covered'])} | {pct(row['task_success'])} "
            f"| {row['questions_per_instruction']:.2f} | {row['options_per_instruction']:.1f} "
            f"| {row['words_per_instruction']:.1f} | {row['max_options_read']} |"
        )
    return rows


STRATEGY_HEADER = [
    "| strategy | ends in the room when the set held it | task success | questions | options read | words heard | most options in a question |",
    "| --- | --- | --- | --- | --- | --- | --- |",
]


def perception_rows(r: dict) -> list:
    p = r.get("perception") or {}
    rows = []
    for key, label in (
        ("room_type", "room type (likeliest)"),
        ("object", "object named"),
        ("colour", "colour of a true object"),
        ("material", "material of a true object"),
    ):
        t = p.get(key) or {}
        said = t.get("said", 0)
        share = t.get("true_", 0) / said if said else None
        rows.append(f"| {label} | {said:,} | {pct(share)} |")
    return rows


def results_md(r: dict, summary: str) -> str:
    d = r["data"]
    e = r.get("embodied") or {}
    w = e.get("work", {})
    drives = w.get("drives", {})
    lines = [
        "# Results on the bundled defaults",
        "",
        "Written by `scripts/make_docs.sh` from the run in `runs/experiment` "
        f"(`cargo run --release -- experiment`; model `{r['model']}`, seed {r['seed']}). "
        f"{d['test_floors']} test floors ({d['test_rooms']} rooms), {d['calibration_floors']} "
        f"calibration floors ({d['calibration_rooms']} rooms); the agent is not told the setting "
        "and uses one calibration pooled over the three settings. Help is any question, so an "
        "empty set (an open question) is help without success.",
        "",
        "## Recognition (the paper's Fig. 3)",
        "",
        f"Average over the settings; coverage and set size at alpha = {r['alpha']}; the "
        "operating points are the best point of each curve within the window (`no point`: the "
        "curve has none there).",
        "",
        "| method | success, help <= 15% | success, normalized size <= 0.13 | coverage, fixed split | coverage, floor re-splits | set size |",
        "| --- | --- | --- | --- | --- | --- |",
        *recognition_rows(r),
        "",
        f"Bound: a question at best turns one failure into a success, so at help rate h no "
        f"method exceeds No Help's success + h: here {pct(r['comparisons']['no_help_success'])} "
        "+ h. The paper reports ~12% for No Help, 31% for CP at 15% help and 53% at normalized "
        "size 0.13.",
        "",
        "![Success against normalized set size](fig3a_success_vs_set_size.png)",
        "![Success against help rate](fig3b_success_vs_help_rate.png)",
        "![Coverage against 1 - alpha](coverage_vs_alpha.png)",
        "![Coverage per setting, pooled and calibrated by detail](coverage_by_setting.png)",
        "![A floor with the intended room and two sets](fig4_qualitative.png)",
        "",
        "## With the person and the chair in the loop",
        "",
        f"Every test instruction under every method and alpha ({w.get('episodes', 0):,} "
        f"episodes from {w.get('dialogues_run', 0):,} dialogues and {drives.get('drives_run', 0):,} "
        f"drives; {drives.get('steps_run', 0):,} physics steps simulated and "
        f"{drives.get('steps_replayed', 0):,} replayed). Task success: the chair stops in the "
        f"intended room; at alpha = {r['alpha']} for the methods that have one.",
        "",
        "| method | task success | collision-free | SPL | questions | options read | task, help <= 15% | task, normalized size <= 0.13 |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
        *embodied_rows(r),
        "",
        "![Task success against normalized set size](fig3a_embodied_task_success_vs_set_size.png)",
        "![Task success against help rate](fig3b_embodied_task_success_vs_help_rate.png)",
        "",
        "## The question: two strategies on the same instructions and sets",
        "",
        f"The paper's rule at alpha = {r['alpha']}: `narrow` (short questions, at most four "
        "options, each worded apart) against `read-all` (every room of the set read out at once, "
        "the old behaviour). See [dialogue.md](dialogue.md).",
        "",
        *STRATEGY_HEADER,
        *strategy_rows(r),
        "",
        "## The agent's words for what it saw",
        "",
        "Every room of the test floors read from its view by the agent's own model; the share of "
        "the words it would say that are true of the room (checked against the annotations, "
        "which the agent never reads).",
        "",
        "| word | said | true |",
        "| --- | --- | --- |",
        *perception_rows(r),
        "",
        "## The run's summary",
        "",
        "```text",
        summary.rstrip(),
        "```",
        "",
    ]
    return "\n".join(lines)


def readme_block(r: dict) -> str:
    e = r.get("embodied") or {}
    at = e.get("at_alpha", {})
    avg = r["settings"].get("average", {})
    lines = [
        f"On the bundled defaults ({r['data']['test_floors']} test floors, alpha = {r['alpha']}; "
        "the whole tables are in [docs/results.md](docs/results.md)):",
        "",
        "| method | first set holds the room | task success | collision-free | questions | task, help <= 15% |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, label in ORDER:
        row = at.get(name)
        if row is None or name not in ("lac-plus1", "ask-when-unsure", "simple-set", "no-help"):
            continue
        lines.append(
            f"| {label} | {pct(avg.get(name, {}).get('coverage'))} | {pct(row['task_success'])} "
            f"| {pct(row['collision_free_task_success'])} | {row['questions_per_instruction']:.2f} "
            f"| {no_point(e.get('task_success_at_help_rate_0_15', {}).get(name))} |"
        )
    if (e.get("strategies") or {}):
        lines += [
            "",
            "The question, the paper's rule at the same alpha (see [docs/dialogue.md](docs/dialogue.md)):",
            "",
            *STRATEGY_HEADER,
            *strategy_rows(r),
        ]
    return "\n".join(lines)


def performance_md(r: dict, t: dict) -> str:
    e = r.get("embodied") or {}
    w = e.get("work", {})
    lines = [
        "# Performance",
        "",
        "Written by `scripts/make_docs.sh`, which times the default run it makes "
        "(`/usr/bin/time -v`, dataset already generated) on the machine it runs on: "
        f"{cpu_model()}, {os.cpu_count()} logical CPUs.",
        "",
        "| what | figure |",
        "| --- | --- |",
    ]
    if t:
        lines.append(
            f"| `swpc experiment` on the defaults | {t.get('wall_s', 0):.1f} s wall, "
            f"{t.get('user_s', 0) + t.get('sys_s', 0):.1f} s CPU, {t.get('peak_mb', 0):.0f} MB peak |"
        )
    if w:
        lines.append(
            f"| its embodied sweep | {w.get('episodes', 0):,} episodes, "
            f"{w.get('dialogues_run', 0):,} dialogues, {w.get('texts_scored', 0):,} answers scored |"
        )
    crit = ROOT / "target" / "criterion"
    benches = []
    if crit.is_dir():
        for est in sorted(crit.glob("**/new/estimates.json")):
            name = str(est.parent.parent.relative_to(crit))
            median = json.loads(est.read_text())["median"]["point_estimate"]
            benches.append((name, median))
    if benches:
        lines += [
            "",
            "Criterion medians found under `target/criterion` (`cargo bench -p <crate>`):",
            "",
            "| bench | median |",
            "| --- | --- |",
        ]
        for name, ns in benches:
            shown = f"{ns / 1e6:.3f} ms" if ns >= 1e5 else f"{ns / 1e3:.2f} µs"
            lines.append(f"| `{name}` | {shown} |")
    lines.append("")
    return "\n".join(lines)


def physics_md(base: dict, base_time: dict, variants: Path) -> str:
    lines = [
        "# Physics settings",
        "",
        "Written by `scripts/make_docs.sh`, which runs the experiment again under each "
        "`[physics]` setting below (`swpc experiment --config FILE`). CPU is each run's CPU "
        "time over the default run's; agreement is the share of the recorded-style episodes "
        "(`episodes.jsonl`) whose arrival and collision-free arrival equal the reference's.",
        "",
        "| `[physics]` | CPU | episodes agreeing with the reference: arrival / collision-free | paper's rule at alpha: task, collision-free, SPL |",
        "| --- | --- | --- | --- |",
    ]

    def load(folder: Path):
        res = json.loads((folder / "results.json").read_text())
        eps = {}
        for line in (folder / "episodes.jsonl").read_text().splitlines():
            if line.strip():
                o = json.loads(line)
                key = (o["scan"], o["level"], o["target"], o["setting"])
                eps[key] = (o["task_success"], o["task_success"] and o["collisions"] == 0)
        return res, eps, timing(folder / "time.txt")

    runs = {"defaults": (base, None, base_time)}
    for folder in sorted(p for p in variants.iterdir() if p.is_dir()):
        runs[folder.name] = load(folder)
    ref = runs.get("reference")
    cpu0 = base_time.get("user_s", 0) + base_time.get("sys_s", 0)
    for name, (res, eps, t) in runs.items():
        label = (variants / name / "label.txt")
        label = label.read_text().strip() if label.is_file() else "defaults"
        cpu = t.get("user_s", 0) + t.get("sys_s", 0)
        ratio = f"{cpu / cpu0:.2f}" if cpu0 > 0 and cpu > 0 else "-"
        agree = "-"
        if ref is not None and eps is not None and name != "reference":
            keys = [k for k in eps if k in ref[1]]
            if keys:
                a = sum(eps[k][0] == ref[1][k][0] for k in keys) / len(keys)
                b = sum(eps[k][1] == ref[1][k][1] for k in keys) / len(keys)
                agree = f"{pct(a)} / {pct(b)} of {len(keys)}"
        row = (res.get("embodied") or {}).get("at_alpha", {}).get("lac-plus1")
        task = (
            f"{pct(row['task_success'])}, {pct(row['collision_free_task_success'])}, {row['spl']:.3f}"
            if row
            else "-"
        )
        lines.append(f"| {label} | {ratio} | {agree} | {task} |")
    lines.append("")
    return "\n".join(lines)


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    run = Path(sys.argv[1])
    r = json.loads((run / "results.json").read_text())
    summary = (run / "summary.txt").read_text()
    t = timing(Path(sys.argv[2]))
    docs = ROOT / "docs"
    write(docs / "results.md", results_md(r, summary))
    write(docs / "performance.md", performance_md(r, t))
    if len(sys.argv) > 3:
        write(docs / "physics.md", physics_md(r, t, Path(sys.argv[3])))
    readme = ROOT / "README.md"
    text = readme.read_text()
    block = re.compile(r"(<!-- results:begin -->\n)(?:.*?\n)?(<!-- results:end -->)", re.S)
    if not block.search(text):
        print("README.md has no results block", file=sys.stderr)
        return 1
    write(readme, block.sub(lambda m: m.group(1) + readme_block(r) + "\n" + m.group(2), text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
