"""Reads a Rerun recording with Rerun's own Python reader (`rerun.experimental.RrdReader`) and
prints, as one JSON document, its stores and, per entity path, the rows, timelines and
components found, for the Rust test to check.

Usage: check_rrd.py FILE.rrd
"""

import json
import sys

import rerun.experimental as rx


def main(path):
    reader = rx.RrdReader(path)
    recordings = reader.recordings()
    blueprints = reader.blueprints()
    entities = {}
    for chunk in reader.stream().to_chunks():
        e = entities.setdefault(
            str(chunk.entity_path),
            {"rows": 0, "static": False, "timelines": [], "columns": []},
        )
        e["rows"] += chunk.num_rows
        e["static"] = e["static"] or bool(chunk.is_static)
        for name in chunk.timeline_names:
            if name not in e["timelines"]:
                e["timelines"].append(name)
        for field in chunk.to_record_batch().schema:
            if field.name not in e["columns"]:
                e["columns"].append(field.name)
    blueprint_entities = []
    for bp in blueprints:
        for chunk in reader.stream(store=bp).to_chunks():
            blueprint_entities.append(str(chunk.entity_path))
    json.dump(
        {
            "recordings": [
                {"application_id": str(r.application_id), "kind": str(r.kind)} for r in recordings
            ],
            "blueprints": len(blueprints),
            "blueprint_entities": sorted(set(blueprint_entities)),
            "entities": entities,
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main(sys.argv[1])
