"""Reads an episode's MCAP file with the PyPI `mcap` reader (CRCs checked) and decodes every
message: Foxglove protobuf messages through `mcap-protobuf-support`, JSON channels with `json`.
Prints what it found as one JSON document for the Rust test to check.

Usage: check_mcap.py FILE.mcap
"""

import json
import sys

from google.protobuf.json_format import MessageToDict
from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import NonSeekingReader, SeekingReader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class JsonDecoderFactory(McapDecoderFactory):
    """Decodes `json` channels whose schema is a JSON Schema."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding != "json":
            return None
        if schema is not None and schema.encoding != "jsonschema":
            return None
        return lambda data: json.loads(data)


def main(path):
    out = {
        "messages": 0,
        "file_order_is_time_order": True,
        "topics": {},
        "dialogue": [],
        "poses": [],
        "tf": [],
        "scene_entities": {},
        "images": {},
        "json": {},
    }
    last_log_time = -1
    factories = [ProtobufDecoderFactory(), JsonDecoderFactory()]
    with open(path, "rb") as f:
        reader = NonSeekingReader(f, validate_crcs=True, decoder_factories=factories)
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            log_time_order=False
        ):
            out["messages"] += 1
            if message.log_time < last_log_time:
                out["file_order_is_time_order"] = False
            last_log_time = message.log_time
            topic = channel.topic
            t = out["topics"].setdefault(
                topic,
                {
                    "count": 0,
                    "schema": schema.name if schema else None,
                    "schema_encoding": schema.encoding if schema else None,
                    "message_encoding": channel.message_encoding,
                    "first_log_time": message.log_time,
                    "sequences": [],
                },
            )
            t["count"] += 1
            t["last_log_time"] = message.log_time
            t["sequences"].append(message.sequence)
            if message.publish_time != message.log_time:
                t["publish_time_differs"] = True
            if channel.message_encoding == "json":
                out["json"].setdefault(topic, []).append(decoded)
                continue
            name = schema.name
            if name == "foxglove.Log":
                out["dialogue"].append(
                    {"name": decoded.name, "message": decoded.message,
                     "level": decoded.level, "log_time": message.log_time,
                     "stamp_ns": decoded.timestamp.seconds * 10**9 + decoded.timestamp.nanos}
                )
            elif name == "foxglove.PoseInFrame":
                p = decoded.pose
                out["poses"].append(
                    {"frame_id": decoded.frame_id,
                     "xyz": [p.position.x, p.position.y, p.position.z],
                     "q": [p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w],
                     "stamp_ns": decoded.timestamp.seconds * 10**9 + decoded.timestamp.nanos,
                     "log_time": message.log_time}
                )
            elif name == "foxglove.FrameTransform":
                out["tf"].append([decoded.parent_frame_id, decoded.child_frame_id])
            elif name == "foxglove.SceneUpdate":
                d = MessageToDict(decoded, preserving_proto_field_name=True)
                for e in d.get("entities", []):
                    out["scene_entities"].setdefault(topic, []).append(
                        {"id": e["id"], "frame_id": e.get("frame_id", ""),
                         "lines": [len(l.get("points", [])) for l in e.get("lines", [])],
                         "line_types": [l.get("type", "LINE_STRIP") for l in e.get("lines", [])],
                         "texts": [x.get("text", "") for x in e.get("texts", [])],
                         "cubes": len(e.get("cubes", [])),
                         "spheres": len(e.get("spheres", [])),
                         "frame_locked": e.get("frame_locked", False)}
                    )
            elif name == "foxglove.CompressedImage":
                out["images"][topic] = {
                    "format": decoded.format,
                    "frame_id": decoded.frame_id,
                    "png": decoded.data.startswith(PNG_SIGNATURE),
                    "bytes": len(decoded.data),
                }
            else:
                raise SystemExit(f"unexpected schema {name} on {topic}")
    with open(path, "rb") as f:
        reader = SeekingReader(f, validate_crcs=True)
        summary = reader.get_summary()
        stats = summary.statistics
        out["statistics"] = {
            "message_count": stats.message_count,
            "channel_count": stats.channel_count,
            "chunk_count": stats.chunk_count,
            "message_start_time": stats.message_start_time,
            "message_end_time": stats.message_end_time,
            "channel_message_counts": {
                summary.channels[cid].topic: n
                for cid, n in stats.channel_message_counts.items()
            },
        }
        out["metadata"] = [
            {"name": m.name, "metadata": dict(m.metadata)} for m in reader.iter_metadata()
        ]
        out["header"] = {"profile": reader.get_header().profile,
                         "library": reader.get_header().library}
        # Time order as an indexed reader sees it.
        times = [m.log_time for _, _, m in reader.iter_messages(log_time_order=True)]
        out["indexed_messages"] = len(times)
    for t in out["topics"].values():
        seqs = t.pop("sequences")
        t["sequences_increase"] = all(b > a for a, b in zip(seqs, seqs[1:]))
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
