#!/usr/bin/env python3
"""Fails when a crate of the workspace depends on something its README does not allow.

Each member's README.md states its boundaries in lines of this form (backquoted names):

    - Depends only on: `rand`, `thiserror`            (every direct dependency, exhaustive)
    - Workspace crates it may use: `scenes`, `sim`     (direct dependencies among the members)
    - Never reaches: `ort`, `rerun`                    (not in its dependency tree at all)

Only normal (non-dev, non-build) dependencies count: tests and benches may use anything. The
dependency graph is the one Cargo resolves (`cargo metadata`), so a forbidden crate pulled in
through a third party is caught too.
"""

import json
import pathlib
import re
import subprocess
import sys

RULES = {
    "Depends only on:": "only",
    "Workspace crates it may use:": "workspace",
    "Never reaches:": "never",
}


def read_rules(readme: pathlib.Path) -> dict:
    rules = {}
    if not readme.is_file():
        return rules
    for line in readme.read_text(encoding="utf-8").splitlines():
        text = line.lstrip("-* ").strip()
        for prefix, key in RULES.items():
            if text.startswith(prefix):
                names = re.findall(r"`([^`]+)`", text[len(prefix):])
                if text[len(prefix):].strip().lower().startswith("none"):
                    names = []
                rules[key] = set(names)
    return rules


def main() -> int:
    run = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked"],
        capture_output=True,
        text=True,
    )
    if run.returncode != 0:
        print(f"boundary: cargo metadata failed:\n{run.stderr}", file=sys.stderr)
        return 2
    meta = json.loads(run.stdout)
    packages = {p["id"]: p for p in meta["packages"]}
    members = set(meta["workspace_members"])
    member_names = {packages[m]["name"] for m in members}
    # Normal dependencies of every resolved package, by id.
    normal = {}
    for node in meta["resolve"]["nodes"]:
        normal[node["id"]] = [
            d["pkg"]
            for d in node["deps"]
            if any(k["kind"] is None for k in d["dep_kinds"])
        ]

    def closure(root: str) -> set:
        seen, stack = set(), list(normal.get(root, []))
        while stack:
            pid = stack.pop()
            if pid in seen:
                continue
            seen.add(pid)
            stack.extend(normal.get(pid, []))
        return {packages[p]["name"] for p in seen}

    failures = []
    checked = 0
    for mid in sorted(members, key=lambda m: packages[m]["name"]):
        pkg = packages[mid]
        name = pkg["name"]
        readme = pathlib.Path(pkg["manifest_path"]).parent / "README.md"
        rules = read_rules(readme)
        if not rules:
            if name != "swpc":
                failures.append(f"{name}: {readme} states no boundaries")
            continue
        checked += 1
        direct = {packages[p]["name"] for p in normal[mid]}
        if "only" in rules:
            for extra in sorted(direct - rules["only"]):
                failures.append(f"{name} depends on `{extra}`, which {readme} does not allow")
        if "workspace" in rules:
            for extra in sorted((direct & member_names) - rules["workspace"]):
                failures.append(
                    f"{name} depends on the workspace crate `{extra}`, which {readme} does not allow"
                )
        if "never" in rules:
            reached = closure(mid)
            for bad in sorted(reached & rules["never"]):
                failures.append(f"{name} reaches `{bad}`, which {readme} forbids")
    for f in failures:
        print(f"boundary: {f}", file=sys.stderr)
    if failures:
        return 1
    print(f"boundaries: {checked} crates checked, every dependency allowed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
