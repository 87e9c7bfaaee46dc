#!/usr/bin/env python3
"""Checks models/train/export_clip.py end to end without downloading a checkpoint: builds a tiny,
randomly initialised (seeded) `transformers` CLIP with a hand-made byte-level BPE tokenizer
(CLIP's format: `</w>` word ends, `<|startoftext|>` / `<|endoftext|>`) and CLIP's image
preprocessing, saves it with `save_pretrained`, exports it with export_clip.py, and checks

  * the manifest: context length (77, or 248 with `--context 248` as LongCLIP), pad id, sizes,
    and that the input and output names it gives are the graphs' own;
  * the tokenizer: the exported tokenizer.json, padded and truncated the way the scorer does it
    (agent/src/scorer/onnx.rs: fixed padding to the context length with the manifest's pad id,
    truncation to it), gives the same ids and masks as the Hugging Face tokenizer, and every
    row ends its text with `<|endoftext|>`, also when a text is longer than the context;
  * the graphs: image.onnx and text.onnx, run with onnxruntime on a random image and a few texts
    (one longer than the context), equal `get_image_features` / `get_text_features` within
    `--tol` (1e-4).

With `--swpc target/release/swpc` it also scores an instruction on a floor with the export
(`swpc score --model OUT/model.toml --json`, on tract, and on ONNX Runtime with `--ort-dylib`),
checks the probabilities cover every room and sum to 1 (the model is random, so the ranking means
nothing), and that they equal the PyTorch model's on the same room views (`swpc render`) and
description within `--tol`.

    /work/train-venv/bin/python models/train/check_export.py --out /tmp/tiny-clip
    /work/train-venv/bin/python models/train/check_export.py --context 248 --legacy-eos \\
        --out /tmp/tiny-longclip --swpc target/release/swpc --scene runs/data/synth-s0-h0000 \\
        --ort-dylib .venv/lib/python3.11/site-packages/onnxruntime/capi/libonnxruntime.so.1.31.1

Needs torch, transformers, onnx and onnxruntime. Exits 1 when a check fails.
"""

import argparse
import json
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np
import torch

HERE = Path(__file__).resolve().parent
BOS, EOS = "<|startoftext|>", "<|endoftext|>"
# Words the merges spell out whole; anything else falls back to single bytes, which are all in
# the vocabulary, so every text tokenizes without an unknown token.
WORDS = [
    "the", "a", "to", "me", "take", "you", "could", "please", "room", "bedroom", "kitchen",
    "bathroom", "living", "with", "green", "armchair", "bed", "table", "sofa", "go",
]
TEXTS = [
    "Could you take me to the bedroom?",
    "the kitchen",
    "a bathroom with a green armchair, please!",
    "Zebra-striped yoga mats & 3 ovens",
]


def bytes_to_unicode():
    """CLIP's (and GPT-2's) map of the 256 bytes to printable characters."""
    bs = list(range(ord("!"), ord("~") + 1)) + list(range(ord("¡"), ord("¬") + 1))
    bs += list(range(ord("®"), ord("ÿ") + 1))
    cs = bs[:]
    n = 0
    for b in range(256):
        if b not in bs:
            bs.append(b)
            cs.append(256 + n)
            n += 1
    return dict(zip(bs, (chr(c) for c in cs)))


def bpe(syms, ranks):
    """Applies merges (pair -> rank) to a word's symbols, lowest rank first, as BPE does."""
    while len(syms) > 1:
        pairs = [(ranks.get(p, len(ranks)), i) for i, p in enumerate(zip(syms, syms[1:]))]
        rank, i = min(pairs)
        if rank == len(ranks):
            break
        syms = syms[:i] + [syms[i] + syms[i + 1]] + syms[i + 2:]
    return syms


def tiny_bpe():
    """vocab (CLIP's order: bytes, bytes + `</w>`, merges, then the two specials last, so that
    `<|endoftext|>` has the highest id as in OpenAI's vocabulary) and merges that spell each of
    WORDS as one token."""
    chars = list(bytes_to_unicode().values())
    vocab = chars + [c + "</w>" for c in chars]
    ranks = {}
    for w in WORDS:
        syms = bpe(list(w[:-1]) + [w[-1] + "</w>"], ranks)
        while len(syms) > 1:
            ranks[(syms[0], syms[1])] = len(ranks)
            vocab.append(syms[0] + syms[1])
            syms = [syms[0] + syms[1]] + syms[2:]
    vocab += [BOS, EOS]
    seen = {}
    for t in vocab:
        seen.setdefault(t, len(seen))
    return seen, list(ranks)


def build_checkpoint(ckpt: Path, args):
    from transformers import CLIPConfig, CLIPModel, CLIPTokenizerFast

    src = ckpt.parent / "tokenizer-src"
    src.mkdir(parents=True, exist_ok=True)
    vocab, merges = tiny_bpe()
    (src / "vocab.json").write_text(json.dumps(vocab, ensure_ascii=False))
    (src / "merges.txt").write_text(
        "#version: 0.2\n" + "".join(f"{a} {b}\n" for a, b in merges), encoding="utf-8"
    )
    pad = EOS if args.pad == "eos" else "!"
    tok = CLIPTokenizerFast.from_pretrained(
        src, pad_token=pad, model_max_length=args.context, local_files_only=True
    )
    assert tok.convert_ids_to_tokens(tok("the bedroom")["input_ids"]) == [BOS, "the</w>", "bedroom</w>", EOS], (
        "the tiny BPE does not tokenize as CLIP's"
    )
    torch.manual_seed(args.seed)
    cfg = CLIPConfig(
        text_config=dict(
            vocab_size=len(vocab),
            hidden_size=64,
            intermediate_size=128,
            num_hidden_layers=2,
            num_attention_heads=4,
            max_position_embeddings=args.context,
            bos_token_id=vocab[BOS],
            # OpenAI's checkpoints say 2 here, which makes transformers pool at the highest id
            # (argmax); newer ones give the real id, pooled at its first occurrence.
            eos_token_id=2 if args.legacy_eos else vocab[EOS],
            pad_token_id=tok.pad_token_id,
        ),
        vision_config=dict(
            hidden_size=64,
            intermediate_size=128,
            num_hidden_layers=2,
            num_attention_heads=4,
            image_size=224,
            patch_size=32,
        ),
        projection_dim=32,
        # A larger init than the default keeps the embeddings far from zero, so that the
        # absolute tolerance means something.
        initializer_factor=args.init,
    )
    model = CLIPModel(cfg).eval()
    model.save_pretrained(ckpt)
    tok.save_pretrained(ckpt)
    if args.vocab_files:
        # As older checkpoints: vocab.json and merges.txt, no tokenizer.json.
        (ckpt / "tokenizer.json").unlink()
        for f in ["vocab.json", "merges.txt"]:
            (ckpt / f).write_bytes((src / f).read_bytes())
    pre = {
        "crop_size": {"height": 224, "width": 224},
        "do_center_crop": True,
        "do_convert_rgb": True,
        "do_normalize": True,
        "do_rescale": True,
        "do_resize": True,
        "image_mean": [0.48145466, 0.4578275, 0.40821073],
        "image_processor_type": "CLIPImageProcessor",
        "image_std": [0.26862954, 0.26130258, 0.27577711],
        "resample": 3,
        "rescale_factor": 1 / 255,
        "size": {"shortest_edge": 224},
    }
    (ckpt / "preprocessor_config.json").write_text(json.dumps(pre, indent=2))
    return tok


class Checks:
    def __init__(self):
        self.failed = []

    def __call__(self, ok, what):
        print(f"  [{'ok' if ok else 'FAIL'}] {what}")
        if not ok:
            self.failed.append(what)


def scorer_tokenize(tokenizer_json: Path, text_spec, texts):
    """Tokenizes like agent/src/scorer/onnx.rs (load_tokenizer and tokenize)."""
    from tokenizers import Tokenizer

    t = Tokenizer.from_file(str(tokenizer_json))
    pad_token = text_spec.get("pad_token") or t.id_to_token(text_spec["pad_id"])
    assert pad_token is not None, f"pad_id {text_spec['pad_id']} is not in the vocabulary"
    L = text_spec["context_length"]
    t.enable_padding(direction="right", pad_id=text_spec["pad_id"], pad_type_id=0, pad_token=pad_token, length=L)
    t.enable_truncation(max_length=L)
    enc = t.encode_batch(texts, add_special_tokens=True)
    ids = np.array([e.ids for e in enc], dtype=np.int64)
    mask = np.array([e.attention_mask for e in enc], dtype=np.int64)
    return ids, mask


def swpc_checks(args, out: Path, man, model, tok, check):
    """Scores the instruction with `swpc score` on the export (tract, and ONNX Runtime with
    --ort-dylib), and compares its probabilities with the PyTorch model's on the same room views
    (`swpc render`, 224 px, so preprocessing is only the normalisation) and description."""
    import os

    from PIL import Image

    base = [str(args.swpc), "score", "--scene", str(args.scene), "--level", str(args.level),
            "--text", args.text, "--model", str(out / "model.toml"), "--json"]
    backends = [("tract", {"SWPC_ORT_BACKEND": "tract"})]
    if args.ort_dylib:
        backends.append(("onnxruntime", {"ORT_DYLIB_PATH": str(args.ort_dylib)}))
    views = out / "views"
    views.mkdir(exist_ok=True)
    ref = None
    for label, env in backends:
        print("$ " + " ".join(f"{k}={v}" for k, v in env.items()) + " " + " ".join(
            f'"{x}"' if " " in x else x for x in base), flush=True)
        r = subprocess.run(base, capture_output=True, text=True, env={**os.environ, **env})
        if r.returncode != 0:
            print(r.stderr)
            check(False, f"swpc score ({label}) exited {r.returncode}")
            continue
        res = json.loads(r.stdout)
        rooms = res["rooms"]
        total = sum(x["prob"] for x in rooms)
        print(f"  swpc: model {res.get('model')!r}, backend {res.get('backend')!r}, "
              f"description {res.get('description')!r}, {len(rooms)} rooms, sum {total:.7f}")
        for x in rooms[:3]:
            print(f"    region {x['region']:>3} {x['label']:<28} {x['prob']:.6f}")
        check(res.get("model") == man["name"], f"swpc ({label}) ran the exported model")
        check(len(rooms) > 0 and abs(total - 1) < 1e-4,
              f"swpc ({label}): probabilities over {len(rooms)} rooms sum to 1")
        if ref is None:
            img, txt = man["image"], man["text"]
            mean = np.array(img["mean"], np.float32)[:, None, None]
            std = np.array(img["std"], np.float32)[:, None, None]
            pix = []
            for x in rooms:
                png = views / f"region{x['region']}.png"
                subprocess.run([str(args.swpc), "render", "--scene", str(args.scene), "--level", str(args.level),
                                "--region", str(x["region"]), "--out", str(png)], check=True, capture_output=True)
                a = np.asarray(Image.open(png).convert("RGB"), np.float32)
                assert a.shape == (img["size"], img["size"], 3), a.shape
                pix.append((a.transpose(2, 0, 1) / 255.0 - mean) / std)
            t = tok([res["description"]], padding="max_length", max_length=txt["context_length"], truncation=True,
                    return_tensors="pt")
            with torch.no_grad():
                ie = model.get_image_features(pixel_values=torch.from_numpy(np.stack(pix)))
                te = model.get_text_features(**t)
                ie = ie if torch.is_tensor(ie) else ie.pooler_output
                te = te if torch.is_tensor(te) else te.pooler_output
                ie = ie / ie.norm(dim=-1, keepdim=True)
                te = te / te.norm(dim=-1, keepdim=True)
                ref = torch.softmax(man["logit_scale"] * (te @ ie.T)[0], 0).numpy()
            ref = {x["region"]: float(p) for x, p in zip(rooms, ref)}
        d = max(abs(x["prob"] - ref[x["region"]]) for x in rooms)
        print(f"  swpc ({label}) against PyTorch on the rendered views: max abs diff {d:.3e}")
        check(d <= args.tol, f"swpc ({label}) probabilities == PyTorch's within {args.tol}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--context", type=int, default=77, help="text positions (77 CLIP, 248 LongCLIP)")
    ap.add_argument("--out", type=Path, default=None, help="where the export goes (default: a temp folder)")
    ap.add_argument("--work", type=Path, default=None, help="where the checkpoint goes (default: a temp folder)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--pad", choices=["eos", "bang"], default="eos",
                    help="pad with <|endoftext|> (OpenAI's tokenizers) or '!', id 0 (LAION's)")
    ap.add_argument("--legacy-eos", action="store_true",
                    help="text_config.eos_token_id = 2, as in OpenAI's checkpoints (argmax pooling)")
    ap.add_argument("--vocab-files", action="store_true",
                    help="give the checkpoint vocab.json and merges.txt instead of tokenizer.json")
    ap.add_argument("--init", type=float, default=4.0, help="CLIP initializer_factor")
    ap.add_argument("--tol", type=float, default=1e-4)
    ap.add_argument("--swpc", type=Path, default=None, help="also run `swpc score` on the export")
    ap.add_argument("--scene", type=Path, default=Path("runs/data/synth-s0-h0000"))
    ap.add_argument("--level", type=int, default=0)
    ap.add_argument("--text", default="Could you take me to the bedroom?")
    ap.add_argument("--ort-dylib", type=Path, default=None,
                    help="also run swpc on ONNX Runtime (libonnxruntime.so.1.31.1)")
    args = ap.parse_args()

    import onnx
    import onnxruntime as ort
    import transformers
    from transformers import CLIPModel, CLIPTokenizerFast

    print(f"torch {torch.__version__}, transformers {transformers.__version__}, onnx {onnx.__version__}, "
          f"onnxruntime {ort.__version__}")
    tmp = tempfile.TemporaryDirectory(prefix="check-export-")
    work = args.work or Path(tmp.name)
    out = args.out or work / "export"
    ckpt = work / ("tiny-longclip" if args.context != 77 else "tiny-clip")
    build_checkpoint(ckpt, args)
    print(f"checkpoint {ckpt}: context {args.context}, pad {args.pad}, legacy eos {args.legacy_eos}, "
          f"tokenizer files {sorted(p.name for p in ckpt.iterdir() if p.suffix in ('.json', '.txt'))}")

    cmd = [sys.executable, str(HERE / "export_clip.py"), "--checkpoint", str(ckpt), "--out", str(out)]
    print("$ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)

    check = Checks()
    model = CLIPModel.from_pretrained(ckpt, local_files_only=True).eval()
    tok = CLIPTokenizerFast.from_pretrained(ckpt, local_files_only=True)
    man = tomllib.loads((out / "model.toml").read_text())
    img, txt = man["image"], man["text"]
    L = txt["context_length"]
    print(f"manifest {out / 'model.toml'}: name {man['name']!r}, context_length {L}, pad_id {txt['pad_id']}, "
          f"image {img['size']}px resize {img.get('resize')} {img['resample']}, logit_scale {man['logit_scale']}")
    check(L == args.context, f"context_length {L} == {args.context}")
    check(txt["pad_id"] == tok.pad_token_id, f"pad_id {txt['pad_id']} == tokenizer's {tok.pad_token_id}")
    check(img["size"] == 224 and img.get("resize", 224) == 224 and img["resample"] == "bicubic",
          "image 224px, resize 224, bicubic")
    check(np.allclose(img["mean"], [0.48145466, 0.4578275, 0.40821073]) and
          np.allclose(img["std"], [0.26862954, 0.26130258, 0.27577711]), "CLIP mean and std")
    check(abs(man["logit_scale"] - model.logit_scale.exp().item()) < 1e-4, "logit_scale = exp(model.logit_scale)")

    img_s = ort.InferenceSession(str(out / img["onnx"]), providers=["CPUExecutionProvider"])
    txt_s = ort.InferenceSession(str(out / txt["onnx"]), providers=["CPUExecutionProvider"])
    i_in = [i.name for i in img_s.get_inputs()]
    i_out = [o.name for o in img_s.get_outputs()]
    t_in = {i.name: i for i in txt_s.get_inputs()}
    t_out = [o.name for o in txt_s.get_outputs()]
    check(i_in == [img["input"]] and i_out == [img["output"]], f"image graph {i_in} -> {i_out}")
    want_in = [txt["input_ids"]] + ([txt["attention_mask"]] if txt.get("attention_mask") else [])
    check(sorted(t_in) == sorted(want_in) and t_out == [txt["output"]], f"text graph {sorted(t_in)} -> {t_out}")
    check(t_in[txt["input_ids"]].shape[1] == L, f"text graph takes [B, {t_in[txt['input_ids']].shape[1]}]")

    # Tokenization: the scorer's way against transformers'. The last text overflows the context.
    long = " ".join(["the green bedroom with a table"] * (L // 5 + 2))
    texts = TEXTS + [long]
    ids, mask = scorer_tokenize(out / txt["tokenizer"], txt, texts)
    hf = tok(texts, padding="max_length", max_length=L, truncation=True, return_tensors="np")
    check(ids.shape == (len(texts), L), f"scorer token ids {ids.shape}")
    check(np.array_equal(ids, hf["input_ids"]) and np.array_equal(mask, hf["attention_mask"]),
          "scorer tokenization == transformers' (ids and mask, padded and truncated)")
    eos = tok.convert_tokens_to_ids(EOS)
    n = mask.sum(1)
    check(all(ids[r, 0] == tok.convert_tokens_to_ids(BOS) and ids[r, n[r] - 1] == eos for r in range(len(texts))),
          "every row: <|startoftext|> first, <|endoftext|> last of its text")
    check(n[-1] == L, f"the long text is truncated to {L} tokens ({n[-1]})")
    unk = [t for t in texts if tok.unk_token_id in tok(t)["input_ids"][1:-1]]
    check(not unk, "no unknown tokens")

    # Embeddings.
    rng = np.random.default_rng(args.seed)
    pixels = rng.standard_normal((2, 3, img["size"], img["size"])).astype(np.float32)
    with torch.no_grad():
        ref_i = model.get_image_features(pixel_values=torch.from_numpy(pixels))
        ref_i = (ref_i if torch.is_tensor(ref_i) else ref_i.pooler_output).numpy()
        ref_t = model.get_text_features(input_ids=torch.from_numpy(ids), attention_mask=torch.from_numpy(mask))
        ref_t = (ref_t if torch.is_tensor(ref_t) else ref_t.pooler_output).numpy()
    got_i = img_s.run([img["output"]], {img["input"]: pixels})[0]
    feed = {txt["input_ids"]: ids}
    if txt.get("attention_mask"):
        feed[txt["attention_mask"]] = mask
    got_t = txt_s.run([txt["output"]], feed)[0]
    for what, ref, got in [("image", ref_i, got_i), ("text", ref_t, got_t)]:
        ok = ref.shape == got.shape
        d = float(np.abs(ref - got).max()) if ok else float("inf")
        unit = lambda x: x / np.linalg.norm(x, axis=1, keepdims=True)
        du = float(np.abs(unit(ref) - unit(got)).max()) if ok else float("inf")
        print(f"  {what}: {got.shape} (torch {ref.shape}), |emb| mean {np.linalg.norm(ref, axis=1).mean():.3f}, "
              f"max abs diff {d:.3e}, unit-normalised {du:.3e}")
        check(ok and d <= args.tol, f"{what} embeddings within {args.tol}")
    # The texts differ, so their embeddings must too (a graph that ignored its input would not).
    check(float(np.abs(got_t[0] - got_t[1]).max()) > 100 * args.tol, "different texts, different embeddings")

    if args.swpc:
        swpc_checks(args, out, man, model, tok, check)

    if check.failed:
        print(f"FAILED: {len(check.failed)} check(s)")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
