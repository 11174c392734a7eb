"""The features of a frozen CNN, kept per distinct image pair while a model trains.

With CL-VO's cascade frozen (the flow prior, as every plan but the fine-tuned rows trains it), the
cascade is a fixed function of its input pair, and it is most of a training step's time (84 % of
tiny CL-VO's on the demo streets). A training set holds few distinct pairs (each frame with its
successor at the strides drawn, mirrored or not) and every epoch and every validation meets them
again, so each is computed once. A pair is keyed by the bytes of its two normalised images, so
any augmentation that changes a pixel is a new pair, never a stale hit.
"""

import hashlib

import torch
import torch.nn as nn

from .vo import consecutive_pairs


class PairFeatureCache:
    """``cache(fn, images)`` equals ``fn(consecutive_pairs(images))`` for a frozen, deterministic ``fn``
    (N, 6, H, W) -> (N, F) and clips ``images`` (B, T+1, 3, H, W), computing only the pairs it has not
    seen. A pair is keyed by the digests of its two frames, each frame hashed once however many pairs
    it is in. New pairs are computed in chunks of exactly ``chunk`` (the last one padded with copies of
    its last pair), so that a pair's features depend on what else was in its batch only as far as the
    kernels of one fixed batch size do: a run resumed with an empty cache, meeting its pairs in other
    company, trains as the uninterrupted one did (computed one at a time they would be as exact, but
    2.5-3.5x slower than batched). Up to ``max_mb`` of features are kept; beyond that, new pairs are
    computed and not kept."""

    def __init__(self, max_mb: float, chunk: int = 16):
        self.max_bytes, self.chunk = int(max_mb * 2**20), chunk
        self.bytes, self.hits, self.misses = 0, 0, 0
        self.refused = False  # a feature was not kept for want of room (later, smaller ones may be)
        self._store: dict[bytes, torch.Tensor] = {}

    def __len__(self) -> int:
        return len(self._store)

    @staticmethod
    def _keys(images: torch.Tensor) -> list[bytes]:
        """The key of each consecutive pair of ``images``, in ``consecutive_pairs``' order. SHA-1, not
        for security (nothing here is adversarial) but because CPUs hash it in hardware: 2.6x
        BLAKE2b's speed here, on 150 kB a frame at every step."""
        B, T1 = images.shape[:2]
        frames = images.detach().contiguous().cpu().flatten(2).numpy()
        digests = [[hashlib.sha1(f.data).digest() for f in clip] for clip in frames]
        return [d[t] + d[t + 1] for d in digests for t in range(T1 - 1)]

    def _keep(self, key: bytes, feature: torch.Tensor) -> None:
        size = feature.numel() * feature.element_size()
        if self.bytes + size <= self.max_bytes:
            self._store[key] = feature
            self.bytes += size
        else:
            self.refused = True

    def _compute(self, fn, rows: torch.Tensor) -> torch.Tensor:
        """``fn`` on up to ``chunk`` pairs, padded to exactly ``chunk`` with copies of the last."""
        return fn(torch.cat([rows, rows[-1:].expand(self.chunk - len(rows), *rows.shape[1:])])).detach()[: len(rows)]

    def prefill(self, fn, clips) -> int:
        """Compute and keep the pairs of ``clips`` (an iterable of (B, T+1, 3, H, W)) not kept yet, in
        full chunks but the last: a training epoch's pairs met before its steps, which then find every
        pair kept, where the few new pairs of a late step each cost a chunk padded to ``chunk`` (36 %
        of the cascade's work on the demo streets). Stops once the cache is full; returns the number
        of new pairs."""
        pending: dict[bytes, torch.Tensor] = {}
        new = 0

        def flush():
            out = self._compute(fn, torch.stack(list(pending.values())))
            for j, key in enumerate(pending):
                self._keep(key, out[j].clone())
            pending.clear()

        for images in clips:
            for key, row in zip(self._keys(images), consecutive_pairs(images)):
                if key not in self._store and key not in pending:
                    pending[key] = row
                    new += 1
                    if len(pending) == self.chunk:
                        flush()
            if self.refused:
                break
        if pending:
            flush()
        return new

    def __call__(self, fn, images: torch.Tensor) -> torch.Tensor:
        keys = self._keys(images)
        first: dict[bytes, int] = {}  # each pair not kept yet, at its first row
        for i, key in enumerate(keys):
            if key not in self._store and key not in first:
                first[key] = i
        self.hits += len(keys) - len(first)
        self.misses += len(first)
        found = {}
        if first:
            pairs, new = consecutive_pairs(images), list(first.items())
            for c in range(0, len(new), self.chunk):
                part = new[c : c + self.chunk]
                out = self._compute(fn, pairs[[i for _, i in part]])
                for j, (key, _) in enumerate(part):
                    found[key] = out[j].clone()
        for key, feature in found.items():
            self._keep(key, feature)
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
