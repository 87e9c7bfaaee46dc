#!/usr/bin/env python3
"""Trains the bundled room-CLIP model: a small CLIP-style dual encoder on top-down room views and
room descriptions of synthetic floors, and exports it to ONNX with CLIP's interface.

Input: a folder written by `swpc dataset export --split train --wording both` (PNG views and
`pairs.jsonl`) of the training floors. A seeded choice of `--val-floors` of them is held out for
validation (never the test or calibration floors, which the export does not hold); the model is
trained on the other floors' texts of the training wording family only, and validated on the
held-out floors in both families, so the gap between the two is the model's overfit to its own
templates. Output: `image.onnx`, `text.onnx`, `tokenizer.json`, `model.toml` and `metrics.json`
in `--out`.

Training is contrastive (symmetric InfoNCE, as in CLIP) with a learned temperature. Batches are
whole floors, so every batch holds in-floor hard negatives: the scorer ranks the rooms of one
floor, and a model that only tells kitchens from bedrooms across houses is not enough. Texts that
are identical (an ambiguous "the bedroom" for two bedrooms) are all positives of each other's
images.

Runs on the CPU; the training machine never needs a GPU. CI never runs this: it uses the
committed ONNX files.
"""

import argparse
import json
import math
import os
import random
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


# ----------------------------------------------------------------------------------------------
# Data


def load_split(folder: Path, image_size: int):
    """Rooms of a dataset export: images as uint8 [N, 3, S, S], and per room its texts by
    wording family and setting."""
    rows = [json.loads(line) for line in (folder / "pairs.jsonl").read_text().splitlines() if line]
    rooms = {}
    for r in rows:
        key = (r["scan_id"], r["level"], r["region"])
        room = rooms.setdefault(
            key, {"image": r["image"], "label": r["label"],
                  "texts": {w: defaultdict(list) for w in WORDINGS}}
        )
        room["texts"][r.get("wording", "training")][r["setting"]].append(r["text"])
    keys = sorted(rooms)
    images = np.zeros((len(keys), 3, image_size, image_size), dtype=np.uint8)
    for i, k in enumerate(keys):
        img = Image.open(folder / rooms[k]["image"]).convert("RGB")
        if img.size != (image_size, image_size):
            img = img.resize((image_size, image_size), Image.BICUBIC)
        images[i] = np.asarray(img).transpose(2, 0, 1)
    floors = defaultdict(list)
    for i, k in enumerate(keys):
        floors[(k[0], k[1])].append(i)
    return {
        "keys": keys,
        "images": torch.from_numpy(images),
        "labels": [rooms[k]["label"] for k in keys],
        "texts": [{w: dict(ts) for w, ts in rooms[k]["texts"].items()} for k in keys],
        "floors": [floors[f] for f in sorted(floors)],
        "floor_ids": sorted(floors),
    }


def hold_out(split, n_val: int, seed: int):
    """Splits an export's floors into (training, validation), `n_val` floors chosen by `seed`."""
    order = list(range(len(split["floors"])))
    random.Random(seed).shuffle(order)
    val = set(order[:n_val])

    def part(keep):
        rooms = [i for f, fl in enumerate(split["floors"]) if keep(f) for i in fl]
        index = {r: j for j, r in enumerate(rooms)}
        floors = [[index[i] for i in fl] for f, fl in enumerate(split["floors"]) if keep(f)]
        return {
            "keys": [split["keys"][i] for i in rooms],
            "images": split["images"][rooms],
            "labels": [split["labels"][i] for i in rooms],
            "texts": [split["texts"][i] for i in rooms],
            "floors": floors,
            "floor_ids": [split["floor_ids"][f] for f in range(len(split["floors"])) if keep(f)],
        }

    return part(lambda f: f not in val), part(lambda f: f in val)


# ----------------------------------------------------------------------------------------------
# Model


class ImageTower(nn.Module):
    """A small CNN: pixel values [B, 3, 224, 224] (CLIP-normalised) -> embeddings [B, D].

    The view is averaged down 2x (224 -> 112) and cut into 8x8 patches (a stride-8
    convolution, 14 x 14 patches), then three 3x3 convolution blocks. Top-down views of rooms
    carry no detail that needs more, and it keeps CPU training to minutes. Global average and
    max pooling together keep both "how much of the room is this colour" and "is there a small
    red thing anywhere".
    """

    def __init__(self, dim: int, width: int = 64):
        super().__init__()
        w = width

        def block(cin, cout, stride):
            return nn.Sequential(
                nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False),
                nn.BatchNorm2d(cout),
                nn.ReLU(inplace=True),
            )

        self.stem = nn.Sequential(
            nn.AvgPool2d(2),
            nn.Conv2d(3, w, 8, stride=8, bias=False),  # 112 -> 14
            nn.BatchNorm2d(w),
            nn.ReLU(inplace=True),
        )
        self.body = nn.Sequential(
            block(w, w, 1),
            block(w, 2 * w, 2),  # 7
            block(2 * w, 2 * w, 1),
        )
        self.proj = nn.Linear(4 * w, dim)

    def forward(self, pixel_values):
        x = self.body(self.stem(pixel_values))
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
    def __init__(self, vocab: int, context: int, dim: int):
        super().__init__()
        self.image = ImageTower(dim)
        self.text = TextTower(vocab, context, dim)
        self.logit_scale = nn.Parameter(torch.tensor(math.log(10.0)))


# ----------------------------------------------------------------------------------------------
# Training

MEAN = torch.tensor([0.48145466, 0.4578275, 0.40821073]).view(1, 3, 1, 1)
STD = torch.tensor([0.26862954, 0.26130258, 0.27577711]).view(1, 3, 1, 1)


def normalise(images_u8):
    return (images_u8.to(torch.float32) / 255.0 - MEAN) / STD


def augment(images_u8, rng: random.Random):
    """Random quarter turns and mirror images: a top-down view has no preferred orientation."""
    out = []
    for img in images_u8:
        img = torch.rot90(img, rng.randrange(4), dims=(1, 2))
        if rng.random() < 0.5:
            img = torch.flip(img, dims=(2,))
        out.append(img)
    return torch.stack(out)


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
            if t not in self.cache:
                self.cache[t] = self.tok.encode(t).ids[: self.context]
            e = self.cache[t]
            ids[i, : len(e)] = e
            mask[i, : len(e)] = 1
        return torch.from_numpy(ids), torch.from_numpy(mask)


def pick_text(texts_by_setting, rng: random.Random, weights):
    settings = [s for s in SETTINGS if texts_by_setting.get(s)]
    s = rng.choices(settings, weights=[weights[x] for x in settings])[0]
    return rng.choice(texts_by_setting[s])


def contrastive_loss(img, txt, texts, logit_scale):
    img = F.normalize(img, dim=-1)
    txt = F.normalize(txt, dim=-1)
    logits = logit_scale.exp().clamp(max=100.0) * img @ txt.t()
    # Identical texts are positives of each other's images.
    ids = {t: i for i, t in enumerate(dict.fromkeys(texts))}
    tid = torch.tensor([ids[t] for t in texts])
    pos = (tid[:, None] == tid[None, :]).to(torch.float32)
    target = pos / pos.sum(dim=1, keepdim=True)
    loss_i = -(target * logits.log_softmax(dim=1)).sum(dim=1).mean()
    loss_t = -(target * logits.t().log_softmax(dim=1)).sum(dim=1).mean()
    return (loss_i + loss_t) / 2


def floor_batches(floors, rooms_per_batch: int, rng: random.Random):
    order = list(range(len(floors)))
    rng.shuffle(order)
    batch = []
    for f in order:
        batch.extend(floors[f])
        if len(batch) >= rooms_per_batch:
            yield batch
            batch = []
    if batch:
        yield batch


@torch.no_grad()
def embed_images(model, images_u8, bs=128):
    out = []
    for i in range(0, len(images_u8), bs):
        out.append(F.normalize(model.image(normalise(images_u8[i : i + bs])), dim=-1))
    return torch.cat(out)


@torch.no_grad()
def embed_texts(model, encoder, texts, bs=256):
    out = []
    for i in range(0, len(texts), bs):
        ids, mask = encoder(texts[i : i + bs])
        out.append(F.normalize(model.text(ids, mask), dim=-1))
    return torch.cat(out)


@torch.no_grad()
def evaluate(model, encoder, split, wording="training"):
    """Per setting, texts of one wording family: top-1, top-3 and room-type accuracy of the
    intended room among the rooms of its floor, and chance (1/K averaged over the queries). One
    text per room and setting (the first the export wrote), scored against every room of the
    room's floor."""
    model.eval()
    img = embed_images(model, split["images"])
    scale = float(model.logit_scale.exp().clamp(max=100.0))
    result = {}
    for s in SETTINGS:
        hits1 = hits3 = type_ok = n = 0
        chance = 0.0
        nll = 0.0
        for floor in split["floors"]:
            q = [i for i in floor if split["texts"][i][wording].get(s)]
            if not q:
                continue
            texts = [split["texts"][i][wording][s][0] for i in q]
            t = embed_texts(model, encoder, texts)
            logits = scale * t @ img[floor].t()
            logp = logits.log_softmax(dim=1)
            order = logits.argsort(dim=1, descending=True)
            for row, i in enumerate(q):
                j = floor.index(i)
                rank = (order[row] == j).nonzero().item()
                hits1 += rank == 0
                hits3 += rank < 3
                type_ok += split["labels"][floor[order[row][0]]] == split["labels"][i]
                nll -= float(logp[row, j])
                chance += 1.0 / len(floor)
                n += 1
        if n:
            result[s] = {
                "queries": n,
                "top1": hits1 / n,
                "top3": hits3 / n,
                "type": type_ok / n,
                "chance": chance / n,
                "nll": nll / n,
            }
    model.train()
    return result


def export(model, out: Path, context: int, image_size: int):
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

    px = torch.zeros(2, 3, image_size, image_size)
    torch.onnx.export(
        ImageGraph(model),
        (px,),
        str(out / "image.onnx"),
        input_names=["pixel_values"],
        output_names=["image_embeds"],
        dynamic_axes={"pixel_values": {0: "batch"}, "image_embeds": {0: "batch"}},
        opset_version=17,
        dynamo=False,
    )
    ids = torch.ones(2, context, dtype=torch.int64)
    mask = torch.ones(2, context, dtype=torch.int64)
    torch.onnx.export(
        TextGraph(model),
        (ids, mask),
        str(out / "text.onnx"),
        input_names=["input_ids", "attention_mask"],
        output_names=["text_embeds"],
        dynamic_axes={"input_ids": {0: "batch"}, "attention_mask": {0: "batch"}, "text_embeds": {0: "batch"}},
        opset_version=17,
        dynamo=False,
    )


def write_manifest(out: Path, logit_scale: float, context: int, image_size: int, notes: str):
    text = f"""# The bundled room-CLIP model: see README.md beside this file.
name = "roomclip-small"
logit_scale = {logit_scale:.6f}
notes = "{notes}"

[image]
onnx = "image.onnx"
input = "pixel_values"
output = "image_embeds"
size = {image_size}
resize = {image_size}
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
"""
    tmp = out / "model.toml.tmp"
    tmp.write_text(text)
    os.replace(tmp, out / "model.toml")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--train", type=Path, required=True,
                    help="export folder of the training floors (swpc dataset export --split train --wording both)")
    ap.add_argument("--val-floors", type=int, default=12,
                    help="training floors held out for validation")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--minutes", type=float, default=0, help="stop after this long (0: no limit)")
    ap.add_argument("--rooms-per-batch", type=int, default=192)
    ap.add_argument("--dim", type=int, default=128)
    ap.add_argument("--context", type=int, default=32)
    ap.add_argument("--vocab", type=int, default=1500)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-every", type=int, default=0, help="evaluate every N epochs (0: at the end only)")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()

    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    rng = random.Random(args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    image_size = 224

    t0 = time.time()
    exported = load_split(args.train, image_size)
    train, val = hold_out(exported, args.val_floors, args.seed)
    del exported
    print(f"loaded {len(train['keys'])} training rooms on {len(train['floors'])} floors, "
          f"{len(val['keys'])} validation rooms on {len(val['floors'])} training floors held out "
          f"in {time.time() - t0:.0f} s", flush=True)
    if not any(ts for room in val["texts"] for ts in room["evaluation"].values()):
        sys.exit(f"{args.train}: no texts of the evaluation wording (export with --wording both)")

    # Only the training family is trained on; the tokenizer learns only its words.
    corpus = [t for room in train["texts"] for ts in room["training"].values() for t in ts]
    tokenizer = train_tokenizer(corpus, args.vocab, args.out / "tokenizer.json")
    encoder = Encoder(tokenizer, args.context)
    lengths = sorted(len(tokenizer.encode(t).ids) for t in corpus)
    print(f"tokenizer: {tokenizer.get_vocab_size()} tokens; text length p50 {lengths[len(lengths) // 2]}, "
          f"max {lengths[-1]} (context {args.context})", flush=True)

    model = RoomClip(tokenizer.get_vocab_size(), args.context, args.dim)
    params = sum(p.numel() for p in model.parameters())
    print(f"parameters: {params / 1e6:.2f} M", flush=True)
    steps_per_epoch = math.ceil(len(train["keys"]) / args.rooms_per_batch)
    total = steps_per_epoch * args.epochs
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=0.05)

    def lr_at(progress: float) -> float:
        # Linear warm-up over the first 5%, then cosine decay to 2% of the peak. Progress is the
        # share of the time budget when one is given (so a run ends annealed whenever the
        # machine is slower than expected), else the share of the steps.
        if progress < 0.05:
            return args.lr * progress / 0.05
        t = min(1.0, (progress - 0.05) / 0.95)
        return args.lr * (0.02 + 0.98 * 0.5 * (1.0 + math.cos(math.pi * t)))
    weights = {"detailed": 0.4, "brief": 0.35, "ambiguous": 0.25}

    step = 0
    history = []
    start = time.time()
    stop = False
    for epoch in range(args.epochs):
        losses = []
        for batch in floor_batches(train["floors"], args.rooms_per_batch, rng):
            imgs = normalise(augment(train["images"][batch], rng))
            texts = [pick_text(train["texts"][i]["training"], rng, weights) for i in batch]
            ids, mask = encoder(texts)
            loss = contrastive_loss(model.image(imgs), model.text(ids, mask), texts, model.logit_scale)
            elapsed = time.time() - start
            progress = elapsed / (args.minutes * 60) if args.minutes else step / total
            for g in opt.param_groups:
                g["lr"] = lr_at(progress)
            opt.zero_grad()
            loss.backward()
            opt.step()
            step += 1
            losses.append(loss.item())
            if args.minutes and progress >= 1.0:
                stop = True
                break
        elapsed = time.time() - start
        line = {"epoch": epoch + 1, "loss": float(np.mean(losses)), "minutes": elapsed / 60,
                "logit_scale": float(model.logit_scale.exp())}
        if args.eval_every and (epoch + 1) % args.eval_every == 0:
            line["val"] = {w: evaluate(model, encoder, val, w) for w in WORDINGS}
        history.append(line)
        print(json.dumps(line), flush=True)
        if stop:
            break

    train_minutes = (time.time() - start) / 60
    final = {w: evaluate(model, encoder, val, w) for w in WORDINGS}
    scale = float(model.logit_scale.exp().clamp(max=100.0))
    export(model, args.out, args.context, image_size)
    write_manifest(args.out, scale, args.context, image_size,
                   f"trained by models/train/train.py on {len(train['keys'])} rooms of "
                   f"{len(train['floors'])} synthetic floors")
    metrics = {
        "train_rooms": len(train["keys"]),
        "train_floors": len(train["floors"]),
        "validation_rooms": len(val["keys"]),
        "validation_floors": [f"{s} {l}" for s, l in val["floor_ids"]],
        "parameters": params,
        "epochs": len(history),
        "train_minutes": train_minutes,
        "threads": args.threads,
        "logit_scale": scale,
        "validation": final,
        "history": history,
    }
    (args.out / "metrics.json").write_text(json.dumps(metrics, indent=1))
    print(json.dumps({"validation": final}, indent=1))


if __name__ == "__main__":
    main()
