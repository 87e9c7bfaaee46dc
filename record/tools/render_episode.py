"""Draws a recorded episode from its MCAP file alone: the floor map, the room footprints and
labels, the planned path, the travelled trajectory, collisions and the chair's final pose.

Usage: render_episode.py FILE.mcap OUT.png [--px-per-m N]
Needs the PyPI packages mcap, mcap-protobuf-support and pillow (scripts/requirements-test.txt).
"""

import argparse
import io
import json
import math

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from PIL import Image, ImageDraw


def read(path):
    ep = {"regions": None, "map": None, "plan": [], "poses": [], "collisions": [], "chair": None,
          "set": None, "instruction": None}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()], validate_crcs=True)
        for schema, channel, message in reader.iter_messages():
            t = channel.topic
            if channel.message_encoding == "json":
                v = json.loads(message.data)
                if t == "/floor/regions":
                    ep["regions"] = v
                elif t == "/chair/info":
                    ep["chair"] = v
                elif t == "/decision/set":
                    ep["set"] = v
                elif t == "/instruction":
                    ep["instruction"] = v["text"]
                continue
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()], validate_crcs=True)
        for schema, channel, message, m in reader.iter_decoded_messages(
            topics=["/floor/map", "/plan", "/chair/pose", "/collisions"]
        ):
            t = channel.topic
            if t == "/floor/map":
                ep["map"] = Image.open(io.BytesIO(m.data)).convert("RGB")
            elif t == "/plan":
                ep["plan"] = [(p.x, p.y) for p in m.entities[0].lines[0].points]
            elif t == "/chair/pose":
                q = m.pose.orientation
                yaw = 2 * math.atan2(q.z, q.w)
                ep["poses"].append((m.pose.position.x, m.pose.position.y, yaw))
            elif t == "/collisions":
                for e in m.entities:
                    p = e.spheres[0].pose.position
                    ep["collisions"].append((p.x, p.y))
    return ep


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mcap")
    ap.add_argument("out")
    ap.add_argument("--px-per-m", type=float, default=60.0)
    args = ap.parse_args()
    ep = read(args.mcap)
    regions = ep["regions"]["regions"]
    xs = [p[0] for r in regions for p in r["footprint_m"]]
    ys = [p[1] for r in regions for p in r["footprint_m"]]
    margin = 0.6
    x0, x1 = min(xs) - margin, max(xs) + margin
    y0, y1 = min(ys) - margin, max(ys) + margin
    s = args.px_per_m
    w, h = int((x1 - x0) * s), int((y1 - y0) * s)

    def px(x, y):
        return ((x - x0) * s, (y1 - y) * s)

    img = Image.new("RGB", (w, h), "white")
    m = ep["regions"]["map"]
    if ep["map"] is not None and m is not None:
        mw, mh = ep["map"].size
        mpp = m["metres_per_pixel"]
        ox, oy = m["origin_m"]
        scaled = ep["map"].resize((int(mw * mpp * s), int(mh * mpp * s)), Image.NEAREST)
        img.paste(scaled, tuple(int(v) for v in px(ox, oy)))
    d = ImageDraw.Draw(img)
    in_set = set(ep["set"]["regions"]) if ep["set"] else set()
    for r in regions:
        pts = [px(*p) for p in r["footprint_m"]]
        d.line(pts + [pts[0]], fill=(200, 30, 30) if r["index"] in in_set else (40, 40, 40),
               width=4 if r["index"] in in_set else 2)
        # The label sits in the room's lower-left corner, clear of the paths.
        lx = min(p[0] for p in pts) + 10
        ly = max(p[1] for p in pts) - 22
        label = f'{r["label"]} ({r["index"]})' + (" in set" if r["index"] in in_set else "")
        d.text((lx, ly), label, fill="black")
    if len(ep["plan"]) >= 2:
        d.line([px(*p) for p in ep["plan"]], fill=(30, 144, 255), width=8)
    if len(ep["poses"]) >= 2:
        d.line([px(x, y) for x, y, _ in ep["poses"]], fill=(230, 60, 60), width=2)
    for cx, cy in ep["collisions"]:
        x, y = px(cx, cy)
        d.ellipse([x - 6, y - 6, x + 6, y + 6], outline=(255, 0, 0), width=3)
    if ep["poses"] and ep["chair"]:
        x, y, yaw = ep["poses"][-1]
        l, wd = ep["chair"]["length_m"] / 2, ep["chair"]["width_m"] / 2
        c, sn = math.cos(yaw), math.sin(yaw)
        corners = [(x + c * a - sn * b, y + sn * a + c * b)
                   for a, b in [(l, wd), (-l, wd), (-l, -wd), (l, -wd)]]
        d.polygon([px(*p) for p in corners], outline=(60, 60, 180), fill=(90, 90, 200))
    if ep["instruction"]:
        d.text((8, 6), f'"{ep["instruction"]}"', fill="black")
    d.text((8, h - 16), "blue: plan   red: travelled   circle: collision   box: chair at the end",
           fill="black")
    img.save(args.out, optimize=True)


if __name__ == "__main__":
    main()
