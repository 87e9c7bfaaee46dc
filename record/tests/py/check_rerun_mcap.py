"""Imports an episode's MCAP file with Rerun's own MCAP importer
(`rerun.experimental.McapReader`) and prints, per entity path, the columns it decoded into, as
one JSON document: Foxglove protobuf messages become Rerun archetypes (Transform3D, TextLog,
EncodedImage, InstancePoses3D) or reflected protobuf messages, proving that Rerun can read the
schemas the file embeds.

Usage: check_rerun_mcap.py FILE.mcap
"""

import json
import sys

import rerun.experimental as rx


def main(path):
    reader = rx.McapReader(path, timeline_type="duration")
    entities = {}
    for chunk in reader.stream().to_chunks():
        e = entities.setdefault(str(chunk.entity_path), {"rows": 0, "columns": []})
        # Static chunks describe the channel and schema; the messages are the timed rows.
        if not chunk.is_static:
            e["rows"] += chunk.num_rows
        for field in chunk.to_record_batch().schema:
            if field.name not in e["columns"]:
                e["columns"].append(field.name)
    json.dump({"entities": entities}, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
