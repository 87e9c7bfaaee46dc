#!/usr/bin/env python3
"""Writes the scan `fixtureMP3D` in the conventions of the released Matterport3D files.

Run from anywhere: `python3 scenes/tests/data/mp3d/make_fixture.py` (standard library only).
It rewrites `fixtureMP3D/` beside this script: the official layout

    fixtureMP3D/house_segmentations/fixtureMP3D.house
    fixtureMP3D/house_segmentations/panorama_to_region.txt
    fixtureMP3D/region_segmentations/region<k>.ply

and copies the `.house` file to `fuzz/seeds/house/released.house`, a seed for the fuzzers.

Nothing in it is copied from a released file: it is made from the documented facts, listed here
with their sources.

- `data_organization.md` (niessner/Matterport): the record layouts of `ASCII 1.1`; region label
  codes; `-` for a null text; `#` for a space in a category name; the region PLYs' face
  properties `face_material` (the segment id), `face_segment` (the object instance id) and
  `face_category` (the raw category index of `category_mapping.tsv`).
- smartscenes/sstk `HouseLoader.js`: floor surfaces (and their vertices) are labelled `F`.
- niessner/Matterport `mpview/mp.cpp` (`ReadAsciiFile`, `WriteAsciiFile`): -1 for "none" in a
  reference (a region on no level, a portal's side in no region, an object or panorama in no
  region); a height of 0 is filled in by the reader; a portal's six numbers are the two ends of
  its span; the box of a level without regions is the null box, written as +-FLT_MAX by `%g`.
- habitat-sim `Mp3dSemanticScene.cpp`: an E record's id is region index * 1000000 + the
  segment's id within the region.
- The region PLY header of the released files: binary little endian, vertex `float x y z nx ny
  nz tx ty` and `uchar red green blue`, face `list uchar int vertex_indices` and `int
  material_id segment_id category_id` (as documented by the loaders that read them).

The raw category indices are invented for the fixture and differ from the mpcat40 indices they
map to, so that a reader that takes a face's `category_id` for an mpcat40 index gets them wrong.

The floor: level 0 holds a hallway (region 0), a kitchen (1) and a bedroom (2) in a row along x,
each 4 m deep, 2.5 m high, with 1 m wide doors at y 1.5..2.5 between them; the walls are the
rooms' inner surfaces, as scanned, 0.2 m apart between rooms. Region 3 is a scrap of junk on no
level. Level 1 has no regions and the null box.
"""

import os
import struct

SCAN = "fixtureMP3D"
HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, SCAN)
SEED = os.path.join(HERE, "..", "..", "..", "..", "fuzz", "seeds", "house", "released.house")
H = 2.5
DOOR_Y = (1.5, 2.5)
DOOR_TOP = 2.1
FLT_MAX = "3.40282e+38"

# (category_index, raw category index, raw name, mpcat40 index, mpcat40 name)
CATEGORIES = [
    (0, 1, "wall", 1, "wall"),
    (1, 4, "floor", 2, "floor"),
    (2, 3, "ceiling", 17, "ceiling"),
    (3, 2, "door", 4, "door"),
    (4, 11, "kitchen#cabinet", 7, "cabinet"),
    (5, 8, "table", 5, "table"),
    (6, 7, "chair", 3, "chair"),
    (7, 10, "bed", 11, "bed"),
    (8, 42, "shelf", 31, "shelving"),
]
RAW = {c[2]: c[1] for c in CATEGORIES}
CAT = {c[2]: c[0] for c in CATEGORIES}

WALL = (222, 220, 212)
CEILING = (240, 240, 238)

# Regions: index, level, label, x range, floor colour, height written in the R record.
ROOMS = [
    (0, 0, "h", (0.0, 4.0), (150, 140, 120), 2.5),
    (1, 0, "k", (4.2, 8.0), (205, 200, 185), 2.5),
    # The bedroom's height is written 0, as version 1.0 files hold it: readers fill it in.
    (2, 0, "b", (8.2, 12.0), (120, 88, 60), 0.0),
]


def fmt(v):
    """A number as the official writer's `%g` writes it."""
    return "%g" % v


def line(*fields):
    return "  ".join(" ".join(fmt(x) if isinstance(x, float) else str(x) for x in group)
                     if isinstance(group, tuple) else
                     (fmt(group) if isinstance(group, float) else str(group))
                     for group in fields) + "\n"


class Mesh:
    """A region mesh: vertices and triangles with their ids."""

    def __init__(self):
        self.vertices = []  # (x, y, z, nx, ny, nz, r, g, b)
        self.faces = []  # (a, b, c, material_id, segment_id, category_id)

    def quad(self, corners, normal, color, ids):
        """A quad, its corners counter-clockwise seen from the side its normal points to."""
        base = len(self.vertices)
        for p in corners:
            self.vertices.append((*p, *normal, *color))
        self.faces.append((base, base + 1, base + 2, *ids))
        self.faces.append((base, base + 2, base + 3, *ids))

    def box(self, lo, hi, color, ids):
        """A closed box, its faces outward."""
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        self.quad([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, 1), color, ids)
        self.quad([(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)], (0, 0, -1), color, ids)
        self.quad([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, -1, 0), color, ids)
        self.quad([(x1, y1, z0), (x0, y1, z0), (x0, y1, z1), (x1, y1, z1)], (0, 1, 0), color, ids)
        self.quad([(x0, y1, z0), (x0, y0, z0), (x0, y0, z1), (x0, y1, z1)], (-1, 0, 0), color, ids)
        self.quad([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (1, 0, 0), color, ids)

    def write(self, path):
        header = (
            "ply\n"
            "format binary_little_endian 1.0\n"
            f"element vertex {len(self.vertices)}\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\n"
            "property float tx\nproperty float ty\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n"
            f"element face {len(self.faces)}\n"
            "property list uchar int vertex_indices\n"
            "property int material_id\nproperty int segment_id\nproperty int category_id\n"
            "end_header\n"
        )
        out = bytearray(header.encode("ascii"))
        for (x, y, z, nx, ny, nz, r, g, b) in self.vertices:
            out += struct.pack("<8f3B", x, y, z, nx, ny, nz, 0.0, 0.0, r, g, b)
        for (a, b, c, m, s, k) in self.faces:
            out += struct.pack("<B3i3i", 3, a, b, c, m, s, k)
        with open(path, "wb") as f:
            f.write(out)


def wall_x(mesh, x, y0, y1, facing, door, ids):
    """The wall surface at x from y0 to y1, facing +x (1) or -x (-1), with the door gap."""
    pieces = [(y0, y1, 0.0, H)]
    if door:
        pieces = [(y0, DOOR_Y[0], 0.0, H), (DOOR_Y[1], y1, 0.0, H),
                  (DOOR_Y[0], DOOR_Y[1], DOOR_TOP, H)]
    for (a, b, z0, z1) in pieces:
        if facing > 0:
            corners = [(x, a, z0), (x, b, z0), (x, b, z1), (x, a, z1)]
        else:
            corners = [(x, b, z0), (x, a, z0), (x, a, z1), (x, b, z1)]
        mesh.quad(corners, (facing, 0, 0), WALL, ids)


def wall_y(mesh, y, x0, x1, facing, ids):
    """The wall surface at y from x0 to x1, facing +y (1) or -y (-1)."""
    if facing > 0:
        corners = [(x1, y, 0.0), (x0, y, 0.0), (x0, y, H), (x1, y, H)]
    else:
        corners = [(x0, y, 0.0), (x1, y, 0.0), (x1, y, H), (x0, y, H)]
    mesh.quad(corners, (0, facing, 0), WALL, ids)


def main():
    os.makedirs(os.path.join(OUT, "house_segmentations"), exist_ok=True)
    os.makedirs(os.path.join(OUT, "region_segmentations"), exist_ok=True)

    objects = []  # (region, category name or None, lo, hi)
    segments = []  # (object index, id, area, lo, hi)
    meshes = {}

    def add_object(region, name, lo, hi):
        objects.append((region, name, lo, hi))
        k = len(objects) - 1
        local = sum(1 for o in objects if o[0] == region) - 1
        # Segments of an object in no region get ids of their own, past every region's.
        seg_id = (region if region >= 0 else 999) * 1000000 + local
        a, b, c = (hi[i] - lo[i] for i in range(3))
        segments.append((k, seg_id, 2 * (a * b + b * c + a * c), lo, hi))
        raw = RAW[name] if name else -1
        return (seg_id, k, raw)

    for (r, _level, _label, (x0, x1), color, _height) in ROOMS:
        m = Mesh()
        ids = add_object(r, "floor", (x0, 0.0, 0.0), (x1, 4.0, 0.0))
        m.quad([(x0, 0.0, 0.0), (x1, 0.0, 0.0), (x1, 4.0, 0.0), (x0, 4.0, 0.0)], (0, 0, 1),
               color, ids)
        ids = add_object(r, "ceiling", (x0, 0.0, H), (x1, 4.0, H))
        m.quad([(x0, 0.0, H), (x0, 4.0, H), (x1, 4.0, H), (x1, 0.0, H)], (0, 0, -1), CEILING,
               ids)
        ids = add_object(r, "wall", (x0, 0.0, 0.0), (x1, 4.0, H))
        wall_y(m, 0.0, x0, x1, 1, ids)
        wall_y(m, 4.0, x0, x1, -1, ids)
        # West walls face +x into the room, east walls -x; doors join 0-1 and 1-2.
        wall_x(m, x0, 0.0, 4.0, 1, r > 0, ids)
        wall_x(m, x1, 0.0, 4.0, -1, r < 2, ids)
        meshes[r] = m

    def furniture(region, name, lo, hi, color):
        ids = add_object(region, name, lo, hi)
        meshes[region].box(lo, hi, color, ids)

    furniture(0, "shelf", (0.2, 3.5, 0.0), (1.4, 3.9, 1.8), (90, 60, 40))
    furniture(1, "table", (5.4, 0.3, 0.0), (6.8, 1.1, 0.75), (160, 110, 60))
    furniture(1, "chair", (5.8, 1.15, 0.0), (6.3, 1.45, 0.9), (60, 60, 160))
    # The kitchen's cabinets stand in its second floor polygon, along the north wall.
    furniture(1, "kitchen#cabinet", (4.4, 3.45, 0.0), (7.8, 4.0, 0.9), (230, 230, 230))
    furniture(2, "bed", (10.0, 0.5, 0.0), (11.8, 2.5, 0.55), (200, 40, 40))
    # An object the annotators gave no category.
    ids = add_object(2, None, (8.4, 3.5, 0.0), (8.8, 3.9, 0.3))
    meshes[2].box((8.4, 3.5, 0.0), (8.8, 3.9, 0.3), (40, 160, 40), ids)

    # Region 3: junk floating above the house, on no level, with a scrap of mesh.
    junk = Mesh()
    ids = add_object(3, None, (1.0, 5.0, 5.0), (1.5, 5.5, 5.5))
    junk.box((1.0, 5.0, 5.0), (1.5, 5.5, 5.5), (128, 128, 128), ids)
    meshes[3] = junk
    # An object in no region.
    add_object(-1, None, (6.0, 2.0, 2.3), (6.2, 2.2, 2.4))

    # Surfaces: each room's floor polygon; the hallway's is written clockwise; the kitchen
    # has two (the main floor and the strip along its north wall).
    surfaces = []  # (region, polygon)
    surfaces.append((0, [(0.0, 0.0), (0.0, 4.0), (4.0, 4.0), (4.0, 0.0)]))
    surfaces.append((1, [(4.2, 0.0), (8.0, 0.0), (8.0, 3.4), (4.2, 3.4)]))
    surfaces.append((1, [(4.2, 3.4), (8.0, 3.4), (8.0, 4.0), (4.2, 4.0)]))
    surfaces.append((2, [(8.2, 0.0), (12.0, 0.0), (12.0, 4.0), (8.2, 4.0)]))
    surfaces.append((3, [(1.0, 5.0), (1.5, 5.0), (1.5, 5.5)]))

    panoramas = [
        ("7f0c1e6b2a9d4c3e8b5a6f1d2c3b4a59", 0, (2.0, 2.0, 1.55)),
        ("0a1b2c3d4e5f60718293a4b5c6d7e8f9", 1, (6.0, 2.0, 1.55)),
        ("c0ffee00c0ffee00c0ffee00c0ffee00", 2, (9.5, 3.0, 1.55)),
        # A panorama placed in no region.
        ("5e5e5e5e5e5e5e5e5e5e5e5e5e5e5e5e", -1, (4.1, 2.0, 1.55)),
    ]

    house = []
    n_vertices = sum(len(p) for _, p in surfaces)
    n_images = 2
    house.append("ASCII 1.1\n")
    house.append(line("H", SCAN, "-", n_images, len(panoramas), n_vertices, len(surfaces),
                      len(segments), len(objects), len(CATEGORIES), 4, 4, 2,
                      (0, 0, 0, 0, 0), (0.0, 0.0, 0.0, 12.0, 6.0, 6.0), (0, 0, 0, 0, 0)))
    house.append(line("L", 0, 3, "-", (6.0, 2.0, 0.0), (0.0, 0.0, 0.0, 12.0, 4.0, H),
                      (0, 0, 0, 0, 0)))
    # A level without regions: its box is the null box, as `%g` writes +-FLT_MAX.
    house.append("L  1 0  -  6 2 3  " + " ".join([FLT_MAX] * 3 + ["-" + FLT_MAX] * 3)
                 + "  0 0 0 0 0\n")
    for (r, level, label, (x0, x1), _c, height) in ROOMS:
        house.append(line("R", r, level, (0, 0), label, (0.5 * (x0 + x1), 2.0, 0.0),
                          (x0, 0.0, 0.0, x1, 4.0, H), float(height), (0, 0, 0, 0)))
    house.append(line("R", 3, -1, (0, 0), "Z", (1.25, 5.25, 5.0), (1.0, 5.0, 5.0, 1.5, 5.5, 5.5),
                      0.5, (0, 0, 0, 0)))
    # Portals: the two inner doors (the second written from its high end to its low end, as
    # a span may be), the front door to no region, and a portal to the junk region.
    house.append(line("P", 0, 0, 1, "door", (4.0, 1.5, 0.0, 4.2, 2.5, DOOR_TOP), (0, 0, 0, 0)))
    house.append(line("P", 1, 1, 2, "door", (8.2, 2.5, DOOR_TOP, 8.0, 1.5, 0.0), (0, 0, 0, 0)))
    house.append(line("P", 2, 0, -1, "door", (0.0, 1.5, 0.0, 0.0, 2.5, DOOR_TOP), (0, 0, 0, 0)))
    house.append(line("P", 3, 3, 1, "-", (1.0, 4.0, 4.0, 1.5, 4.0, 5.0), (0, 0, 0, 0)))
    for s, (r, poly) in enumerate(surfaces):
        z = 5.0 if r == 3 else 0.0
        xs, ys = [p[0] for p in poly], [p[1] for p in poly]
        house.append(line("S", s, r, 0, "F", (sum(xs) / len(xs), sum(ys) / len(ys), z),
                          (0, 0, 1), (min(xs), min(ys), z, max(xs), max(ys), z),
                          (0, 0, 0, 0, 0)))
    v = 0
    for s, (r, poly) in enumerate(surfaces):
        z = 5.0 if r == 3 else 0.0
        for (x, y) in poly:
            house.append(line("V", v, s, "F", (x, y, z), (0, 0, 1), (0, 0, 0)))
            v += 1
    for i, (name, r, pos) in enumerate(panoramas):
        house.append(line("P", name, i, r, 0, pos, (0, 0, 0, 0, 0)))
    for i in range(n_images):
        name, _, (px, py, pz) = panoramas[0]
        c, s = (1.0, 0.0) if i == 0 else (0.0, 1.0)
        ext = (c, -s + 0.0, 0.0, px, s, c, 0.0, py, 0.0, 0.0, 1.0, pz, 0.0, 0.0, 0.0, 1.0)
        intr = (1075.0, 0.0, 629.5, 0.0, 1075.0, 511.5, 0.0, 0.0, 1.0)
        house.append(line("I", i, 0, name, 1, i, ext, intr, (1280, 1024), (px, py, pz),
                          (0, 0, 0, 0, 0)))
    for (i, raw, name, m, mname) in CATEGORIES:
        house.append(line("C", i, raw, name, m, mname, (0, 0, 0, 0, 0)))
    for i, (r, name, lo, hi) in enumerate(objects):
        centre = tuple(0.5 * (lo[k] + hi[k]) for k in range(3))
        radii = tuple(0.5 * (hi[k] - lo[k]) for k in range(3))
        cat = CAT[name] if name else -1
        house.append(line("O", i, r, cat, centre, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), radii,
                          (0, 0, 0, 0, 0, 0, 0, 0)))
    for i, (obj, seg_id, area, lo, hi) in enumerate(segments):
        centre = tuple(0.5 * (lo[k] + hi[k]) for k in range(3))
        house.append(line("E", i, obj, seg_id, float(area), centre, (*lo, *hi), (0, 0, 0, 0, 0)))
    for path in [os.path.join(OUT, "house_segmentations", SCAN + ".house"), SEED]:
        with open(path, "w") as f:
            f.write("".join(house))

    labels = {0: "h", 1: "k", 2: "b", -1: "-"}
    with open(os.path.join(OUT, "house_segmentations", "panorama_to_region.txt"), "w") as f:
        for i, (name, r, _) in enumerate(panoramas):
            f.write(f"{i} {name} {r} {labels[r]}\n")

    for r, m in meshes.items():
        m.write(os.path.join(OUT, "region_segmentations", f"region{r}.ply"))


if __name__ == "__main__":
    main()
