#!/usr/bin/env python3
"""Exports a CLIP or LongCLIP checkpoint in Hugging Face `transformers` format (a local folder
with config.json, the weights, preprocessor_config.json and the tokenizer files) to the
interface the SwPC scorer runs, and writes its manifest:

    image.onnx  pixel_values [B, 3, H, W] f32  ->  image_embeds [B, D] f32
    text.onnx   input_ids [B, L] i64, attention_mask [B, L] i64  ->  text_embeds [B, D] f32
    tokenizer.json, model.toml

Local files only: nothing is downloaded. LongCLIP checkpoints converted to this format carry
their 248-position text embeddings, and the context length is read from the config, so the
same command exports them.

    python models/train/export_clip.py --checkpoint /data/longclip-L --out models/longclip-L
    swpc score --model models/longclip-L/model.toml ...

Needs `torch`, `onnx` and `transformers` (not in requirements-train.txt: only this script uses
transformers; 5.15.1 keeps its tokenizers==0.22.2, and 4.57 works too).

models/train/check_export.py checks it on a tiny random CLIP (`--context 248`: LongCLIP-like):
ONNX embeddings equal PyTorch's within 1e-4, and with `--swpc` so do swpc score's probabilities.
"""

import argparse
import json
import os
import shutil
from pathlib import Path

import torch


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--checkpoint", type=Path, required=True, help="a local transformers CLIP folder")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--name", default=None, help="model name in the manifest (default: folder name)")
    ap.add_argument("--opset", type=int, default=17)
    args = ap.parse_args()

    from transformers import CLIPModel, CLIPTokenizerFast

    model = CLIPModel.from_pretrained(args.checkpoint, local_files_only=True).eval()
    tokenizer = CLIPTokenizerFast.from_pretrained(args.checkpoint, local_files_only=True)
    pre = json.loads((args.checkpoint / "preprocessor_config.json").read_text())

    context = int(model.config.text_config.max_position_embeddings)
    crop = pre.get("crop_size", 224)
    crop = crop.get("height", 224) if isinstance(crop, dict) else int(crop)
    size = pre.get("size", crop)
    size = size.get("shortest_edge", crop) if isinstance(size, dict) else int(size)
    # PIL's resample codes: 2 bilinear, 3 bicubic (CLIP's); the scorer has only these two.
    resample = pre.get("resample", 3)
    resample = {2: "bilinear", 3: "bicubic", "bilinear": "bilinear", "bicubic": "bicubic"}.get(
        resample.lower() if isinstance(resample, str) else int(resample)
    )
    if resample is None:
        raise SystemExit(f"resample {pre.get('resample')!r}: the scorer resizes bilinear (2) or bicubic (3) only")
    mean = [float(x) for x in pre.get("image_mean", [0.48145466, 0.4578275, 0.40821073])]
    std = [float(x) for x in pre.get("image_std", [0.26862954, 0.26130258, 0.27577711])]
    pad_id = tokenizer.pad_token_id if tokenizer.pad_token_id is not None else 0
    with torch.no_grad():
        logit_scale = float(model.logit_scale.exp())

    def features(out):
        # transformers 5 returns a BaseModelOutputWithPooling whose pooler_output holds the
        # projected embeddings; 4.x returns the tensor. Exporting the ModelOutput would make
        # last_hidden_state ([B, T, W]) the graph's first output, named image_embeds/text_embeds.
        return out if torch.is_tensor(out) else out.pooler_output

    class ImageGraph(torch.nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, pixel_values):
            return features(self.m.get_image_features(pixel_values=pixel_values))

    class TextGraph(torch.nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, input_ids, attention_mask):
            return features(self.m.get_text_features(input_ids=input_ids, attention_mask=attention_mask))

    args.out.mkdir(parents=True, exist_ok=True)
    with torch.no_grad():
        torch.onnx.export(
            ImageGraph(model),
            (torch.zeros(1, 3, crop, crop),),
            str(args.out / "image.onnx"),
            input_names=["pixel_values"],
            output_names=["image_embeds"],
            dynamic_axes={"pixel_values": {0: "batch"}, "image_embeds": {0: "batch"}},
            opset_version=args.opset,
            dynamo=False,
        )
        # Trace with a real, padded text (BOS, words, EOS, padding masked out), the kind of input
        # the scorer sends, rather than all padding under a mask of ones.
        example = tokenizer(["a photo of a room"], padding="max_length", max_length=context, truncation=True,
                            return_tensors="pt")
        ids, mask = example["input_ids"].to(torch.int64), example["attention_mask"].to(torch.int64)
        torch.onnx.export(
            TextGraph(model),
            (ids, mask),
            str(args.out / "text.onnx"),
            input_names=["input_ids", "attention_mask"],
            output_names=["text_embeds"],
            dynamic_axes={"input_ids": {0: "batch"}, "attention_mask": {0: "batch"}, "text_embeds": {0: "batch"}},
            opset_version=args.opset,
            dynamo=False,
        )
    src_tok = args.checkpoint / "tokenizer.json"
    if src_tok.is_file():
        shutil.copyfile(src_tok, args.out / "tokenizer.json")
    else:
        tokenizer.backend_tokenizer.save(str(args.out / "tokenizer.json"))

    name = args.name or args.checkpoint.name
    # json.dumps gives TOML basic strings.
    manifest = f"""# Exported by models/train/export_clip.py from {args.checkpoint.name}.
name = {json.dumps(name)}
logit_scale = {logit_scale:.6f}

[image]
onnx = "image.onnx"
input = "pixel_values"
output = "image_embeds"
size = {crop}
resize = {size}
resample = "{resample}"
mean = {mean}
std = {std}

[text]
onnx = "text.onnx"
tokenizer = "tokenizer.json"
input_ids = "input_ids"
attention_mask = "attention_mask"
output = "text_embeds"
context_length = {context}
pad_id = {pad_id}
"""
    tmp = args.out / "model.toml.tmp"
    tmp.write_text(manifest)
    os.replace(tmp, args.out / "model.toml")
    print(f"wrote {args.out}/model.toml: context {context}, image {crop}px, logit scale {logit_scale:.2f}")


if __name__ == "__main__":
    main()
