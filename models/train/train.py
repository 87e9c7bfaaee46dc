#!/usr/bin/env python3
"""Trains the bundled room-CLIP model: a small CLIP-style dual encoder on top-down room views and
room descriptions of synthetic floors, and exports it to ONNX with CLIP's interface.

Input: a folder written by `swpc dataset export --wording both --phrases` (PNG views,
`pairs.jsonl` and `rooms.jsonl`) of floors that no experiment uses. A seeded choice of
`--val-floors` of them is held out for validation; the model is trained on the other floors'
texts of the training wording family only (descriptions at the paper's three settings and short
phrases), and validated on the held-out floors in both families. Output: `image.onnx`,
`text.onnx`, `tokenizer.json`, `model.toml`, `metrics.json` and `training_floors.txt` (every
floor of the export, the validation floors included) in `--out`.

Training is contrastive (InfoNCE, as in CLIP) with soft targets: a text is a positive of every
room of the batch it is true of (see `Claims`), so "the bedroom" is not taught to prefer one of
three bedrooms, nor "a bed" one of the rooms with a bed. Batches are whole floors, so every
batch holds the in-floor hard negatives the scorer faces, and a second term is the softmax over
each text's own floor, the scorer's own question. After training, the logit scale the scorer
uses is fitted on the validation floors' training-family descriptions (temperature scaling:
the scale that minimises the negative log-likelihood of the intended room among its floor's
rooms); calibration and test floors are never seen, nor the evaluation family's texts.

Runs on the CPU. CI never runs this: it uses the committed ONNX files.
"""

import argparse
import hashlib
import json
import math
import os
import random
import re
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tokenizer import train_tokenizer  # noqa: E402

SETTINGS = ("detailed", "brief", "ambiguous")
WORDINGS = ("training", "evaluation")
IMAGE_SIZE = 224
# The image tower halves the view first (2x2 mean); training reads views already halved.
POOLED = IMAGE_SIZE // 2
TINY = 1e-4
ECE_BINS = 15
# What joins a detailed description to the room's neighbour, in both families: the text after
# the last of these is the neighbour's noun.
LINKS = (", next to the ", ", connected to the ", " near the ", ", opening onto the ",
         ", adjoining the ", ", beside the ", ", off the ", ", by the ")
SIZE_WORDS = ("small", "large", "spacious")


# ----------------------------------------------------------------------------------------------
# Data


def size_word(area_m2: float):
    """The describer's size word of a room (agent::describe::RoomFacts::size_word)."""
    if area_m2 <= 0:
        return None
    if area_m2 < 8.0:
        return "small"
    if area_m2 > 25.0:
        return "spacious"
    if area_m2 > 16.0:
        return "large"
    return None


def halved_views(folder: Path, images, cache: Path):
    """The rooms' views halved to 112 x 112 by 2x2 means (what the image tower's first layer
    does), uint8 [N, 3, 112, 112], cached in `cache` beside the export."""
    if cache.exists():
        arr = np.load(cache, mmap_mode=None)
        if arr.shape[0] == len(images):
            return arr
    arr = np.zeros((len(images), 3, POOLED, POOLED), dtype=np.uint8)
    for i, name in enumerate(images):
        img = np.asarray(Image.open(folder / name).convert("RGB"), dtype=np.float32)
        if img.shape[:2] != (IMAGE_SIZE, IMAGE_SIZE):
            sys.exit(f"{folder / name}: {img.shape[1]}x{img.shape[0]} px, expected {IMAGE_SIZE}")
        h = img.reshape(POOLED, 2, POOLED, 2, 3).mean(axis=(1, 3))
        arr[i] = np.clip(np.rint(h), 0, 255).astype(np.uint8).transpose(2, 0, 1)
        if i % 5000 == 0:
            print(f"  views: {i}/{len(images)}", flush=True)
    tmp = cache.with_suffix(".tmp.npy")
    np.save(tmp, arr)
    os.replace(tmp, cache)
    return arr


class Claims:
    """What a text says of its room, as features a room must have for the text to be true of it.

    A room's features: `label:<type>`, `size:<word>`, `obj:<name>` for every name of each of its
    objects (the generator's and the training family's others), `obj:<name>|<colour, material
    or size>`, `nb:<noun>` for each noun of each neighbour's type, `floor:<colour>|<material>`,
    and `vague:<phrase>` for each vague phrase said of its type anywhere in the export. A text's
    claims are read off the text with its own room's facts (the describer wrote it from them):
    the room's type (not for object phrases), a size word before the noun, each object named
    with the attributes said before it, the neighbour after a link, the floor finish. The text
    is true of a room when the room has every claimed feature; neighbours of the same type are
    not told apart, nor which of two objects of one name has a colour.
    """

    def __init__(self, rooms):
        self.index = {}
        self.label_nouns = defaultdict(set)
        for r in rooms:
            self.label_nouns[r["label"]].update(r["nouns"])
        self.noun_labels = defaultdict(set)
        for label, nouns in self.label_nouns.items():
            for n in nouns:
                self.noun_labels[n].add(label)
        self.vague = defaultdict(set)  # label -> vague phrases said of it

    def fid(self, f: str) -> int:
        i = self.index.get(f)
        if i is None:
            i = self.index[f] = len(self.index)
        return i

    def learn_vague(self, text: str, room):
        """Notes an ambiguous text that is not `<article> <noun>` as a vague phrase of the
        room's type."""
        words = text.split(" ", 1)
        if len(words) == 2 and words[0] in ("a", "an", "the") and words[1] in self.label_nouns[room["label"]]:
            return
        self.vague[room["label"]].add(text)

    def room_features(self, r):
        fs = {f"label:{r['label']}"}
        s = size_word(r["area_m2"])
        if s:
            fs.add(f"size:{s}")
        for o in r["objects"]:
            for n in o["names"]:
                fs.add(f"obj:{n}")
                for a in (o.get("colour"), o.get("material"), o.get("size")):
                    if a:
                        fs.add(f"obj:{n}|{a}")
        for nb in r["neighbours"]:
            for n in self.label_nouns.get(nb, ()):
                fs.add(f"nb:{n}")
        if r.get("floor_colour"):
            fs.add(f"floor:{r['floor_colour']}|{r.get('floor_material') or ''}")
        for p in self.vague.get(r["label"], ()):
            fs.add(f"vague:{p}")
        return [self.fid(f) for f in sorted(fs)]

    def text_claims(self, text: str, setting: str, kind, room):
        """The features `text` (written of `room` at `setting`, or a phrase of `kind`) claims."""
        fs = set()
        t = text
        if setting == "ambiguous":
            if t in self.vague.get(room["label"], ()):
                return [self.fid(f"vague:{t}")]
            return [self.fid(f"label:{room['label']}")]
        if setting != "phrase" or kind == "type":
            fs.add(f"label:{room['label']}")
        if setting == "phrase" and kind == "type":
            return [self.fid(f) for f in fs]
        masked = t
        # The head: "<article> [size] <noun>" of the room's own type.
        nouns = sorted(self.label_nouns[room["label"]], key=len, reverse=True)
        if setting in ("detailed", "floor-aware"):
            m = re.match(r"^(a|an|the) (small|large|spacious) ", t)
            if m and size_word(room["area_m2"]) == m.group(2):
                fs.add(f"size:{m.group(2)}")
        if setting != "phrase":
            for n in nouns:
                i = masked.find(n)
                if i >= 0:
                    masked = masked[:i] + "#" * len(n) + masked[i + len(n):]
                    break
        # The neighbour: the text after the last link.
        if setting in ("detailed", "floor-aware"):
            cut = max((masked.rfind(link), link) for link in LINKS)
            if cut[0] >= 0:
                tail = t[cut[0] + len(cut[1]):]
                if tail in self.noun_labels:
                    fs.add(f"nb:{tail}")
                masked = masked[: cut[0]]
            if room.get("floor_colour"):
                floor = f"{room['floor_colour']} {room.get('floor_material') or ''}".replace("  ", " ").strip()
                if re.search(rf"\b{re.escape(floor)} (floors?|flooring)\b", masked):
                    fs.add(f"floor:{room['floor_colour']}|{room.get('floor_material') or ''}")
                    masked = re.sub(rf"\b{re.escape(floor)} (floors?|flooring)\b", lambda m: "#" * len(m.group(0)), masked)
        # Objects, longest names first, each with the attribute words just before it.
        names = []
        for o in room["objects"]:
            for n in o["names"]:
                names.append((n, o))
        names.sort(key=lambda x: len(x[0]), reverse=True)
        for n, o in names:
            for m in re.finditer(rf"(?<![\w#'-]){re.escape(n)}(?![\w#'-])", masked):
                start, end = m.span()
                if "#" in masked[start:end]:
                    continue
                fs.add(f"obj:{n}")
                before = masked[:start].rstrip()
                window = re.split(r"(?:^|\s)(?:a|an|the|with|and|has|containing|includes|featuring|is|of)\s|,|:", " " + before)[-1]
                same = [p for p in room["objects"] if n in p["names"]]
                for p in same:
                    for a in (p.get("colour"), p.get("material"), p.get("size")):
                        if a and re.search(rf"(?<![\w-]){re.escape(a)}(?![\w-])", window):
                            fs.add(f"obj:{n}|{a}")
                masked = masked[:start] + "#" * (end - start) + masked[end:]
        return [self.fid(f) for f in sorted(fs)]


def load_export(folder: Path):
    """Rooms of a dataset export: halved views, facts, and texts by wording family and setting
    (phrases under setting `phrase`, with their kind), with each text's claims."""
    rooms_rows = [json.loads(line) for line in (folder / "rooms.jsonl").read_text().splitlines() if line]
    key = lambda r: (r["scan_id"], r["level"], r["region"])
    rooms_rows.sort(key=key)
    index = {key(r): i for i, r in enumerate(rooms_rows)}
    texts = [{w: defaultdict(list) for w in WORDINGS} for _ in rooms_rows]
    claims = Claims(rooms_rows)
    pairs = []
    with open(folder / "pairs.jsonl") as f:
        for line in f:
            if not line.strip():
                continue
            r = json.loads(line)
            i = index.get(key(r))
            if i is None:
                sys.exit(f"{folder}/pairs.jsonl: room {key(r)} is not in rooms.jsonl")
            setting = r["setting"]
            if setting == "phrase":
                setting = f"phrase:{r['kind']}"
            pairs.append((i, r.get("wording", "training"), setting, r["text"]))
            if r["setting"] == "ambiguous" and r.get("wording") == "training":
                claims.learn_vague(r["text"], rooms_rows[i])
    room_features = [claims.room_features(r) for r in rooms_rows]
    bad = 0
    for i, w, s, t in pairs:
        if w == "training":
            setting, kind = (s.split(":") + [None])[:2]
            c = claims.text_claims(t, setting, kind, rooms_rows[i])
            if not set(c) <= set(room_features[i]):
                bad += 1
                c = None
        else:
            c = None
        texts[i][w][s].append((t, c))
    images = halved_views(folder, [r["image"] for r in rooms_rows], folder / "views112.npy")
    floors = defaultdict(list)
    for i, r in enumerate(rooms_rows):
        floors[(r["scan_id"], r["level"])].append(i)
    print(f"loaded {len(rooms_rows)} rooms of {len(floors)} floors, {len(pairs)} texts, "
          f"{len(claims.index)} features; {bad} training texts not true of their own room "
          f"(trained on as true of it alone)", flush=True)
    return {
        "rooms": rooms_rows,
        "images": torch.from_numpy(images),
        "labels": [r["label"] for r in rooms_rows],
        "texts": texts,
        "features": room_features,
        "n_features": len(claims.index),
        "floors": [floors[f] for f in sorted(floors)],
        "floor_ids": sorted(floors),
    }


def hold_out(data, n_val: int, seed: int):
    """Splits the export's floors into (training, validation) room lists, `n_val` floors chosen
    by `seed`."""
    order = list(range(len(data["floors"])))
    random.Random(seed).shuffle(order)
    val = set(order[:n_val])
    train_floors = [fl for f, fl in enumerate(data["floors"]) if f not in val]
    val_floors = [fl for f, fl in enumerate(data["floors"]) if f in val]
    val_ids = [data["floor_ids"][f] for f in sorted(val)]
    return train_floors, val_floors, val_ids


# ----------------------------------------------------------------------------------------------
# Model


class ImageTower(nn.Module):
    """A small CNN: pixel values [B, 3, 224, 224] (CLIP-normalised) -> embeddings [B, D].

    The view is halved (2x2 mean, 224 -> 112) and cut into 8x8 patches (a stride-8 convolution,
    14 x 14 patches), then residual 3x3 convolution blocks at 14 x 14 and, after a stride-2
    block, at 7 x 7. Global average and max pooling together keep both "how much of the room is
    this colour" and "is there a small red thing anywhere".
    """

    def __init__(self, dim: int, width: int = 64, blocks: int = 2):
        super().__init__()
        w = width

        def conv(cin, cout, stride):
            return nn.Sequential(
                nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False),
                nn.BatchNorm2d(cout),
                nn.ReLU(inplace=True),
            )

        self.pool = nn.AvgPool2d(2)
        self.stem = nn.Sequential(
            nn.Conv2d(3, w, 8, stride=8, bias=False),  # 112 -> 14
            nn.BatchNorm2d(w),
            nn.ReLU(inplace=True),
        )
        self.high = nn.ModuleList([conv(w, w, 1) for _ in range(blocks)])
        self.down = conv(w, 2 * w, 2)  # 7
        self.low = nn.ModuleList([conv(2 * w, 2 * w, 1) for _ in range(blocks)])
        self.proj = nn.Linear(4 * w, dim)

    def forward(self, pixel_values, halved: bool = False):
        x = pixel_values if halved else self.pool(pixel_values)
        x = self.stem(x)
        for b in self.high:
            x = x + b(x)
        x = self.down(x)
        for b in self.low:
            x = x + b(x)
        pooled = torch.cat([x.mean(dim=(2, 3)), x.amax(dim=(2, 3))], dim=1)
        return self.proj(pooled)


class Block(nn.Module):
    """A pre-norm transformer block with explicit attention (exports to plain ONNX ops)."""

    def __init__(self, dim: int, heads: int):
        super().__init__()
        self.heads = heads
        self.scale = 1.0 / math.sqrt(dim // heads)
        self.ln1 = nn.LayerNorm(dim)
        self.qkv = nn.Linear(dim, 3 * dim)
        self.out = nn.Linear(dim, dim)
        self.ln2 = nn.LayerNorm(dim)
        self.mlp = nn.Sequential(nn.Linear(dim, 4 * dim), nn.GELU(), nn.Linear(4 * dim, dim))

    def forward(self, x, bias):
        b, l, d = x.shape
        h = self.heads
        q, k, v = self.qkv(self.ln1(x)).chunk(3, dim=-1)
        q = q.reshape(b, l, h, d // h).transpose(1, 2)
        k = k.reshape(b, l, h, d // h).transpose(1, 2)
        v = v.reshape(b, l, h, d // h).transpose(1, 2)
        att = (q @ k.transpose(-2, -1)) * self.scale + bias
        att = att.softmax(dim=-1)
        y = (att @ v).transpose(1, 2).reshape(b, l, d)
        x = x + self.out(y)
        return x + self.mlp(self.ln2(x))


class TextTower(nn.Module):
    """A small transformer: input_ids [B, L] and attention_mask [B, L] -> embeddings [B, D],
    by masked mean pooling."""

    def __init__(self, vocab: int, context: int, dim: int, width: int = 96, layers: int = 2, heads: int = 4):
        super().__init__()
        self.tok = nn.Embedding(vocab, width)
        self.pos = nn.Parameter(torch.zeros(context, width))
        nn.init.normal_(self.pos, std=0.02)
        self.blocks = nn.ModuleList([Block(width, heads) for _ in range(layers)])
        self.ln = nn.LayerNorm(width)
        self.proj = nn.Linear(width, dim)

    def forward(self, input_ids, attention_mask):
        mask = attention_mask.to(torch.float32)
        x = self.tok(input_ids) + self.pos[: input_ids.shape[1]]
        bias = ((1.0 - mask) * -1e4)[:, None, None, :]
        for blk in self.blocks:
            x = blk(x, bias)
        x = self.ln(x)
        pooled = (x * mask[:, :, None]).sum(dim=1) / mask.sum(dim=1, keepdim=True).clamp(min=1.0)
        return self.proj(pooled)


class RoomClip(nn.Module):
    def __init__(self, vocab: int, context: int, dim: int, image_width: int, image_blocks: int,
                 text_width: int, text_layers: int):
        super().__init__()
        self.image = ImageTower(dim, image_width, image_blocks)
        self.text = TextTower(vocab, context, dim, text_width, text_layers)
        # CLIP's initial temperature, 0.07.
        self.logit_scale = nn.Parameter(torch.tensor(math.log(1 / 0.07)))


# ----------------------------------------------------------------------------------------------
# Training

MEAN = torch.tensor([0.48145466, 0.4578275, 0.40821073]).view(1, 3, 1, 1)
STD = torch.tensor([0.26862954, 0.26130258, 0.27577711]).view(1, 3, 1, 1)


def normalise(images_u8):
    # Channels-last tensors: the CPU's convolutions run about 1.4x faster on them.
    x = (images_u8.to(torch.float32) / 255.0 - MEAN) / STD
    return x.contiguous(memory_format=torch.channels_last)


def augment(images_u8, gen: torch.Generator):
    """Random quarter turns and mirror images: a top-down view has no preferred orientation."""
    n = images_u8.shape[0]
    turns = torch.randint(0, 4, (n,), generator=gen)
    flips = torch.rand(n, generator=gen) < 0.5
    out = images_u8.clone()
    for k in range(1, 4):
        sel = (turns == k).nonzero().flatten()
        if len(sel):
            out[sel] = torch.rot90(images_u8[sel], k, dims=(2, 3))
    sel = flips.nonzero().flatten()
    if len(sel):
        out[sel] = torch.flip(out[sel], dims=(3,))
    return out


class Encoder:
    """Tokenises texts to fixed-length ids and masks with the trained tokenizer."""

    def __init__(self, tokenizer, context: int):
        self.tok = tokenizer
        self.context = context
        self.cache = {}

    def __call__(self, texts):
        ids = np.zeros((len(texts), self.context), dtype=np.int64)
        mask = np.zeros((len(texts), self.context), dtype=np.int64)
        for i, t in enumerate(texts):
            e = self.cache.get(t)
            if e is None:
                e = self.cache[t] = self.tok.encode(t).ids[: self.context]
            ids[i, : len(e)] = e
            mask[i, : len(e)] = 1
        return torch.from_numpy(ids), torch.from_numpy(mask)


def pick_text(room_texts, rng: random.Random, weights):
    """One training text of a room: a setting (or phrase kind) by `weights`, then a text."""
    keys = [k for k in weights if room_texts.get(k)]
    k = rng.choices(keys, weights=[weights[x] for x in keys])[0]
    return rng.choice(room_texts[k])


def truth_matrix(claims, room_features):
    """[T, R] 1.0 where text t is true of room r: r has every feature t claims. A text without
    claims is true of its own room (the same index) alone. Only the features some text claims are
    looked at."""
    T, R = len(claims), len(room_features)
    col = {}
    for c in claims:
        for f in c or ():
            col.setdefault(f, len(col))
    need = torch.zeros(T, max(1, len(col)))
    for t, c in enumerate(claims):
        for f in c or ():
            need[t, col[f]] = 1.0
    have = torch.zeros(R, max(1, len(col)))
    for r, fs in enumerate(room_features):
        for f in fs:
            j = col.get(f)
            if j is not None:
                have[r, j] = 1.0
    truth = ((need @ have.t()) >= need.sum(dim=1, keepdim=True) - 0.5).to(torch.float32)
    for t, c in enumerate(claims):
        if not c:
            truth[t] = 0.0
        truth[t, t] = 1.0
    return truth


def soft_ce(logits, truth):
    """Cross-entropy against targets uniform over each row's true entries."""
    target = truth / truth.sum(dim=1, keepdim=True).clamp(min=1.0)
    return -(target * logits.log_softmax(dim=1)).sum(dim=1).mean()


def floor_batches(floors, rooms_per_batch: int, rng: random.Random):
    order = list(range(len(floors)))
    rng.shuffle(order)
    batch, spans = [], []
    for f in order:
        spans.append((len(batch), len(batch) + len(floors[f])))
        batch.extend(floors[f])
        if len(batch) >= rooms_per_batch:
            yield batch, spans
            batch, spans = [], []
    if batch:
        yield batch, spans


@torch.no_grad()
def embed_images(model, images_u8, bs=256):
    out = []
    for i in range(0, len(images_u8), bs):
        out.append(F.normalize(model.image(normalise(images_u8[i : i + bs]), halved=True), dim=-1))
    return torch.cat(out)


@torch.no_grad()
def embed_texts(model, encoder, texts, bs=512):
    out = []
    for i in range(0, len(texts), bs):
        ids, mask = encoder(texts[i : i + bs])
        out.append(F.normalize(model.text(ids, mask), dim=-1))
    return torch.cat(out)


@torch.no_grad()
def validation_logits(model, encoder, data, floors, wording):
    """Per setting, the unit-scale similarities of each validation room's first text to the
    rooms of its floor, with the intended room's position and whether the top room's type is
    right: a list of (cosines [K], target, labels [K]) per setting."""
    model.eval()
    out = {}
    rooms = [i for fl in floors for i in fl]
    img = dict(zip(rooms, embed_images(model, data["images"][rooms])))
    for s in SETTINGS:
        queries, texts = [], []
        for fl in floors:
            for j, i in enumerate(fl):
                ts = data["texts"][i][wording].get(s)
                if ts:
                    queries.append((fl, j))
                    texts.append(ts[0][0])
        if not texts:
            continue
        emb = embed_texts(model, encoder, texts)
        rows = []
        for (fl, j), t in zip(queries, emb):
            cos = torch.stack([img[i] for i in fl]) @ t
            rows.append((cos, j, [data["labels"][i] for i in fl]))
        out[s] = rows
    model.train()
    return out


def figures(rows, scale: float):
    """Top-1, top-3, room type of the top room, chance, share of intended rooms with p < 1e-4,
    expected calibration error of the top room and NLL, at logit scale `scale`."""
    n = len(rows)
    hits1 = hits3 = type_ok = tiny = 0
    chance = nll = 0.0
    bins = np.zeros((ECE_BINS, 3))
    for cos, j, labels in rows:
        p = (scale * cos).softmax(dim=0)
        order = p.argsort(descending=True)
        rank = int((order == j).nonzero().item())
        top = int(order[0])
        hits1 += rank == 0
        hits3 += rank < 3
        type_ok += labels[top] == labels[j]
        tiny += float(p[j]) < TINY
        nll -= math.log(max(float(p[j]), 1e-30))
        chance += 1.0 / len(labels)
        conf = float(p[top])
        b = min(int(conf * ECE_BINS), ECE_BINS - 1)
        bins[b] += (conf, float(top == j), 1)
    return {
        "queries": n,
        "top1": hits1 / n,
        "top3": hits3 / n,
        "type": type_ok / n,
        "chance": chance / n,
        "tiny": tiny / n,
        "ece": float(np.abs(bins[:, 0] - bins[:, 1]).sum() / n),
        "nll": nll / n,
    }


def fit_scale(rows, lo=1.0, hi=100.0):
    """The logit scale in [lo, hi] minimising the mean NLL of the intended room (golden-section
    search on the log scale; the NLL is convex in the scale)."""
    cos = [r[0] for r in rows]
    tgt = [r[1] for r in rows]

    def nll(log_s):
        s = math.exp(log_s)
        return -sum(float((s * c).log_softmax(dim=0)[j]) for c, j in zip(cos, tgt)) / len(cos)

    a, b = math.log(lo), math.log(hi)
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = nll(c), nll(d)
    for _ in range(40):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = nll(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = nll(d)
    return math.exp((a + b) / 2)


def export(model, out: Path, context: int):
    model.eval()

    class ImageGraph(nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, pixel_values):
            return self.m.image(pixel_values)

    class TextGraph(nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, input_ids, attention_mask):
            return self.m.text(input_ids, attention_mask)

    px = torch.zeros(2, 3, IMAGE_SIZE, IMAGE_SIZE)
    torch.onnx.export(
        ImageGraph(model), (px,), str(out / "image.onnx"),
        input_names=["pixel_values"], output_names=["image_embeds"],
        dynamic_axes={"pixel_values": {0: "batch"}, "image_embeds": {0: "batch"}},
        opset_version=17, dynamo=False,
    )
    ids = torch.ones(2, context, dtype=torch.int64)
    mask = torch.ones(2, context, dtype=torch.int64)
    torch.onnx.export(
        TextGraph(model), (ids, mask), str(out / "text.onnx"),
        input_names=["input_ids", "attention_mask"], output_names=["text_embeds"],
        dynamic_axes={"input_ids": {0: "batch"}, "attention_mask": {0: "batch"}, "text_embeds": {0: "batch"}},
        opset_version=17, dynamo=False,
    )


def write_atomic(path: Path, text: str):
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_manifest(out: Path, logit_scale: float, context: int, notes: str, provenance: str):
    write_atomic(out / "model.toml", f"""# The bundled room-CLIP model: see README.md beside this file.
name = "roomclip-small"
logit_scale = {logit_scale:.6f}
notes = "{notes}"

[image]
onnx = "image.onnx"
input = "pixel_values"
output = "image_embeds"
size = {IMAGE_SIZE}
resize = {IMAGE_SIZE}
resample = "bicubic"
mean = [0.48145466, 0.4578275, 0.40821073]
std = [0.26862954, 0.26130258, 0.27577711]

[text]
onnx = "text.onnx"
tokenizer = "tokenizer.json"
input_ids = "input_ids"
attention_mask = "attention_mask"
output = "text_embeds"
context_length = {context}
pad_id = 0
{provenance}""")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--train", type=Path, required=True,
                    help="export folder (swpc dataset export --wording both --phrases) of floors no experiment uses")
    ap.add_argument("--val-floors", type=int, default=100, help="floors held out for validation")
    ap.add_argument("--train-floors", type=int, default=0,
                    help="train on at most this many of the other floors (0: all)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--steps", type=int, default=2000,
                    help="optimiser steps (the learning-rate schedule's length)")
    ap.add_argument("--minutes", type=float, default=0,
                    help="a time budget: the schedule follows the steps or the time, whichever is "
                         "further along, so a run on a busy machine stops annealed in time (0: none)")
    ap.add_argument("--rooms-per-batch", type=int, default=256)
    ap.add_argument("--dim", type=int, default=128)
    ap.add_argument("--image-width", type=int, default=64)
    ap.add_argument("--image-blocks", type=int, default=2, help="residual blocks at each resolution")
    ap.add_argument("--text-width", type=int, default=96)
    ap.add_argument("--text-layers", type=int, default=2)
    ap.add_argument("--context", type=int, default=32)
    ap.add_argument("--vocab", type=int, default=2000)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--floor-loss", type=float, default=1.0,
                    help="weight of the softmax over each text's own floor beside the batch's")
    ap.add_argument("--phrase-weight", type=float, default=0.25,
                    help="share of the training texts that are short phrases")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-every", type=int, default=200, help="validate every N steps")
    ap.add_argument("--val-eval-floors", type=int, default=40,
                    help="validation floors of the curve's evaluations (all at the end)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--generator", default="",
                    help="the command that generated the export's scenes, for the provenance "
                         "(e.g. 'swpc scenes generate --houses 1000 --seed 1000')")
    args = ap.parse_args()

    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    rng = random.Random(args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    args.out.mkdir(parents=True, exist_ok=True)

    t0 = time.time()
    data = load_export(args.train)
    train_floors, val_floors, val_ids = hold_out(data, args.val_floors, args.seed)
    if args.train_floors:
        train_floors = train_floors[: args.train_floors]
    train_rooms = [i for fl in train_floors for i in fl]
    print(f"{len(train_rooms)} training rooms on {len(train_floors)} floors, "
          f"{sum(map(len, val_floors))} validation rooms on {len(val_floors)} floors; "
          f"loaded in {time.time() - t0:.0f} s", flush=True)
    if not any(data["texts"][i]["evaluation"] for fl in val_floors for i in fl):
        sys.exit(f"{args.train}: no texts of the evaluation wording (export with --wording both)")

    # Only the training family of the training floors is trained on; the tokenizer learns only
    # its words.
    corpus = sorted({t for i in train_rooms for ts in data["texts"][i]["training"].values() for t, _ in ts})
    tokenizer = train_tokenizer(corpus, args.vocab, args.out / "tokenizer.json")
    encoder = Encoder(tokenizer, args.context)
    lengths = sorted(len(tokenizer.encode(t).ids) for t in corpus[:: max(1, len(corpus) // 20000)])
    print(f"tokenizer: {tokenizer.get_vocab_size()} tokens from {len(corpus)} distinct texts; "
          f"length p50 {lengths[len(lengths) // 2]}, p99 {lengths[int(len(lengths) * 0.99)]}, "
          f"max {lengths[-1]} (context {args.context})", flush=True)

    model = RoomClip(tokenizer.get_vocab_size(), args.context, args.dim, args.image_width,
                     args.image_blocks, args.text_width, args.text_layers)
    model.image.to(memory_format=torch.channels_last)
    params = sum(p.numel() for p in model.parameters())
    print(f"parameters: {params / 1e6:.2f} M (image {sum(p.numel() for p in model.image.parameters()) / 1e6:.2f} M)",
          flush=True)
    decay = [p for n, p in model.named_parameters() if p.ndim >= 2]
    no_decay = [p for n, p in model.named_parameters() if p.ndim < 2]
    opt = torch.optim.AdamW([{"params": decay, "weight_decay": 0.05},
                             {"params": no_decay, "weight_decay": 0.0}], lr=args.lr)
    total = args.steps

    def lr_at(progress: float) -> float:
        # Linear warm-up over the first 3%, then cosine decay to 2% of the peak. Progress is the
        # share of the steps done, or of the time budget when that is further along (so a run
        # on a machine slower than expected ends annealed in time; on one fast enough to do
        # every step it is the same run, whatever the machine).
        if progress < 0.03:
            return args.lr * progress / 0.03
        t = min(1.0, (progress - 0.03) / 0.97)
        return args.lr * (0.02 + 0.98 * 0.5 * (1.0 + math.cos(math.pi * t)))

    pw = args.phrase_weight
    weights = {"detailed": 0.35 * (1 - pw), "brief": 0.35 * (1 - pw), "ambiguous": 0.30 * (1 - pw),
               "phrase:type": pw * 0.25, "phrase:object": pw * 0.25,
               "phrase:colour": pw * 0.25, "phrase:material": pw * 0.25}
    curve_floors = val_floors[: args.val_eval_floors]

    def validate(scale=None):
        res = {}
        for w in WORDINGS:
            rows = validation_logits(model, encoder, data, curve_floors, w)
            s = scale or float(model.logit_scale.exp().clamp(max=100.0))
            res[w] = {k: figures(v, s) for k, v in rows.items()}
        return res

    def batches():
        # Epoch after epoch, each a new seeded order of the floors.
        epoch = 0
        while True:
            epoch += 1
            for batch, spans in floor_batches(train_floors, args.rooms_per_batch, rng):
                yield epoch, batch, spans

    step = 0
    epoch = 0
    history = []
    losses = []
    start = time.time()
    stop = False
    for epoch, batch, spans in batches():
        imgs = normalise(augment(data["images"][batch], gen))
        picked = [pick_text(data["texts"][i]["training"], rng, weights) for i in batch]
        texts = [t for t, _ in picked]
        claims = [c for _, c in picked]
        truth = truth_matrix(claims, [data["features"][i] for i in batch])
        ids, mask = encoder(texts)
        img = F.normalize(model.image(imgs, halved=True), dim=-1)
        txt = F.normalize(model.text(ids, mask), dim=-1)
        scale = model.logit_scale.exp().clamp(max=100.0)
        logits = scale * txt @ img.t()
        loss = (soft_ce(logits, truth) + soft_ce(logits.t(), truth.t())) / 2
        if args.floor_loss > 0:
            same = torch.zeros_like(truth, dtype=torch.bool)
            for a, b in spans:
                same[a:b, a:b] = True
            floor_logits = logits.masked_fill(~same, -1e4)
            loss = loss + args.floor_loss * soft_ce(floor_logits, truth * same)
        elapsed = time.time() - start
        progress = max(step / total, elapsed / (args.minutes * 60) if args.minutes else 0.0)
        for g in opt.param_groups:
            g["lr"] = lr_at(progress)
        opt.zero_grad()
        loss.backward()
        opt.step()
        step += 1
        losses.append(loss.item())
        stop = progress >= 1.0 or step >= total
        if step % args.eval_every == 0 or stop:
            line = {"epoch": epoch, "step": step, "loss": float(np.mean(losses)),
                    "minutes": (time.time() - start) / 60, "rooms_seen": step * args.rooms_per_batch,
                    "logit_scale": float(model.logit_scale.exp()), "val": validate()}
            losses = []
            history.append(line)
            print(json.dumps(line), flush=True)
        if stop:
            break
    train_minutes = (time.time() - start) / 60

    # Temperature: fitted on the validation floors' training-family descriptions, all settings.
    learned = float(model.logit_scale.exp().clamp(max=100.0))
    rows_train = validation_logits(model, encoder, data, val_floors, "training")
    rows_eval = validation_logits(model, encoder, data, val_floors, "evaluation")
    fitted = fit_scale([r for s in SETTINGS for r in rows_train.get(s, [])])
    final = {
        "learned_scale": learned,
        "fitted_scale": fitted,
        "learned": {"training": {s: figures(v, learned) for s, v in rows_train.items()},
                    "evaluation": {s: figures(v, learned) for s, v in rows_eval.items()}},
        "fitted": {"training": {s: figures(v, fitted) for s, v in rows_train.items()},
                   "evaluation": {s: figures(v, fitted) for s, v in rows_eval.items()}},
    }
    print(f"logit scale: learned {learned:.2f}, fitted on the validation floors {fitted:.2f}", flush=True)

    model.image.to(memory_format=torch.contiguous_format)
    export(model, args.out, args.context)
    floors_text = "".join(f"{s} {l}\n" for s, l in data["floor_ids"])
    header = ("# The floors roomclip-small was trained and validated on, \"<scan id> <level>\" a line:\n"
              f"# every floor of {args.generator or args.train}\n")
    write_atomic(args.out / "training_floors.txt", header + floors_text)
    digest = hashlib.sha256((header + floors_text).encode()).hexdigest()
    seeds = {m.group(1) if (m := re.match(r"synth-s(\d+)-h", s)) else None for s, _ in data["floor_ids"]}
    if len(seeds) != 1 or None in seeds:
        sys.exit(f"{args.train}: the floors come from generator seeds {sorted(map(str, seeds))}; "
                 "the provenance records one generated dataset")
    houses = len({s for s, _ in data["floor_ids"]})
    provenance = f"""
# What the model was trained on: `swpc experiment` refuses to calibrate or test on any of these
# floors (the list's SHA-256 guards it).
[provenance]
generator_seed = {next(iter(seeds))}
houses = {houses}
training_floors = "training_floors.txt"
training_floors_sha256 = "{digest}"
wording = "training"
"""
    write_manifest(args.out, fitted, args.context,
                   f"trained by models/train/train.py on {len(train_rooms)} rooms of "
                   f"{len(train_floors)} synthetic floors ({len(val_floors)} more held out for "
                   f"validation and the fitted logit scale), training wording only", provenance)
    metrics = {
        "train_rooms": len(train_rooms),
        "train_floors": len(train_floors),
        "validation_rooms": sum(map(len, val_floors)),
        "validation_floors": [f"{s} {l}" for s, l in val_ids],
        "parameters": params,
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
        "epochs": epoch,
        "steps": step,
        "train_minutes": train_minutes,
        "threads": args.threads,
        "torch": torch.__version__,
        "validation": final,
        "history": history,
    }
    write_atomic(args.out / "metrics.json", json.dumps(metrics, indent=1))
    for which in ("learned", "fitted"):
        for w in WORDINGS:
            for s, m in final[which][w].items():
                print(f"{which:8} {w:10} {s:9} top-1 {m['top1']:.3f} top-3 {m['top3']:.3f} "
                      f"type {m['type']:.3f} p<1e-4 {m['tiny']:.3f} ECE {m['ece']:.3f} NLL {m['nll']:.3f}")


if __name__ == "__main__":
    main()
