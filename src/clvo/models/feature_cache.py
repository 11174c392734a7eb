"""The features of a frozen CNN, kept per distinct image pair while a model trains.

With CL-VO's cascade frozen (the flow prior, as every plan but the fine-tuned rows trains it), the
cascade is a fixed function of its input pair, and it is most of a training step's time (84 % of
tiny CL-VO's on the demo streets). A training set holds few distinct pairs (each frame with its
successor at the strides drawn, mirrored or not) and every epoch and every validation meets them
again, so each is computed once. A pair is keyed by the bytes of its normalised images, so any
augmentation that changes a pixel is a new pair, never a stale hit.
"""

import hashlib

import torch
import torch.nn as nn


class PairFeatureCache:
    """``cache(fn, pairs)`` equals ``fn(pairs)`` for a frozen, deterministic ``fn`` (N, 6, H, W) -> (N, F),
    computing only the pairs it has not seen. New pairs are computed in chunks of exactly ``chunk``
    (the last one padded with copies of its last pair), so that a pair's features depend on what else
    was in its batch only as far as the kernels of one fixed batch size do: a run resumed with an empty
    cache, meeting its pairs in other company, trains as the uninterrupted one did (computed one at a
    time they would be as exact, but 2.5-3.5x slower than batched). Up to ``max_mb`` of features are
    kept; beyond that, new pairs are computed and not kept."""

    def __init__(self, max_mb: float, chunk: int = 16):
        self.max_bytes, self.chunk = int(max_mb * 2**20), chunk
        self.bytes, self.hits, self.misses = 0, 0, 0
        self._store: dict[bytes, torch.Tensor] = {}

    def __len__(self) -> int:
        return len(self._store)

    def __call__(self, fn, pairs: torch.Tensor) -> torch.Tensor:
        flat = pairs.detach().contiguous().cpu().flatten(1)
        keys = [hashlib.blake2b(row.numpy().tobytes(), digest_size=16).digest() for row in flat]
        first: dict[bytes, int] = {}  # each pair not kept yet, at its first row
        for i, key in enumerate(keys):
            if key not in self._store and key not in first:
                first[key] = i
        self.hits += len(keys) - len(first)
        self.misses += len(first)
        new, found = list(first.items()), {}
        for c in range(0, len(new), self.chunk):
            part = new[c : c + self.chunk]
            rows = [i for _, i in part]
            out = fn(pairs[rows + rows[-1:] * (self.chunk - len(rows))]).detach()
            for j, (key, _) in enumerate(part):
                found[key] = out[j].clone()
        for key, feature in found.items():
            size = feature.numel() * feature.element_size()
            if self.bytes + size <= self.max_bytes:
                self._store[key] = feature
                self.bytes += size
        return torch.stack([found[k] if k in found else self._store[k] for k in keys])


def check_cacheable(modules: list[nn.Module]) -> None:
    """A cached CNN must be a fixed function: no trainable parameter, nothing that behaves otherwise in
    training (dropout, batch norm's running statistics)."""
    for m in modules:
        for p_name, p in m.named_parameters():
            if p.requires_grad:
                raise ValueError(f"the cascade's {p_name} is trainable: only a frozen cascade's features can be cached")
        for sub in m.modules():
            if isinstance(sub, (nn.Dropout, nn.modules.batchnorm._BatchNorm)):
                raise ValueError(f"the cascade holds a {type(sub).__name__}, which changes in training: its features cannot be cached")
