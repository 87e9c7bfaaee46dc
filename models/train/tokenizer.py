"""The room-CLIP tokenizer: byte-pair encoding trained with Hugging Face `tokenizers` on the
training descriptions, saved as `tokenizer.json` (read by the Rust `tokenizers` crate).

Lowercase; every character but letters, digits, apostrophes and hyphens becomes a space, so
"the kitchen, next to the hall." and "the kitchen next to the hall" give the same tokens. No
special tokens are added around a text: the text tower pools over the attention mask.
Id 0 is `[PAD]`, id 1 `[UNK]`.
"""

import os
from pathlib import Path

from tokenizers import Regex, Tokenizer, models, normalizers, pre_tokenizers, trainers


def train_tokenizer(corpus, vocab_size: int, path: Path) -> Tokenizer:
    tok = Tokenizer(models.BPE(unk_token="[UNK]"))
    tok.normalizer = normalizers.Sequence(
        [normalizers.NFKC(), normalizers.Lowercase(), normalizers.Replace(Regex(r"[^a-z0-9'\- ]"), " ")]
    )
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    trainer = trainers.BpeTrainer(vocab_size=vocab_size, special_tokens=["[PAD]", "[UNK]"], show_progress=False)
    tok.train_from_iterator(corpus, trainer)
    tmp = Path(str(path) + ".tmp")
    tok.save(str(tmp))
    os.replace(tmp, path)
    return tok
