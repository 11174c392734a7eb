"""Training and validation samples: sub-trajectories of KITTI-layout sequences (paper Sec. IV-D).

Each epoch draws, for each training sequence, ``per_sequence`` sub-trajectories with a random
start and a random length in [min_len, max_len] relative poses, from a generator seeded by
(seed, epoch), so that a resumed run draws the same samples; optionally augmented with frame
strides, reversal and mirroring. Every sample holds up to ``max_len`` poses and its own drawn
length; a batch is cut to the drawn length of its first sample, so the lengths trained are
uniform over [min_len, max_len] as configured (cropping every batch to its shortest member would
train mostly at ``min_len``). The epoch reaches the samples through the keys of an
``EpochSampler`` (``clvo.training.sampling``), never through dataset state a DataLoader worker could
hold stale. Validation uses each held-out sequence cut into consecutive windows.
"""

from dataclasses import dataclass, field

import numpy as np
import torch
from torch.utils.data import Dataset


def relative_targets(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) absolute poses -> (N-1, 6) relative pose vectors of T_{t-1,t} (float32)."""
    from ..geometry import matrix_to_pose, relative_poses

    return matrix_to_pose(relative_poses(torch.from_numpy(poses))).numpy().astype(np.float32)


@dataclass
class Normalizer:
    """Images enter the models as (x / 255 - mean) [/ std] with the training set's statistics."""

    mean: np.ndarray
    std: np.ndarray | None = None

    def __call__(self, frames_uint8: np.ndarray) -> torch.Tensor:
        """(..., H, W, 3) uint8 -> (..., 3, H, W) float32."""
        x = torch.from_numpy(np.array(frames_uint8, copy=True)).float().div_(255.0)
        x -= torch.as_tensor(self.mean, dtype=torch.float32)
        if self.std is not None:
            x /= torch.as_tensor(self.std, dtype=torch.float32)
        return x.movedim(-1, -3)

    def state(self) -> dict:
        return {"mean": [float(v) for v in self.mean], "std": None if self.std is None else [float(v) for v in self.std]}

    @staticmethod
    def from_state(state: dict) -> "Normalizer":
        return Normalizer(np.array(state["mean"], np.float32), None if state["std"] is None else np.array(state["std"], np.float32))


@dataclass
class SequenceData:
    name: str
    frames: np.ndarray  # (N, H, W, 3) uint8, memory-mapped
    targets: np.ndarray  # (N-1, 6) relative pose vectors
    poses: np.ndarray  # (N, 4, 4)


MIRROR = np.array([-1, 1, 1, 1, -1, -1], np.float32)  # [tx, ty, tz, rx, ry, rz] under x -> -x


@dataclass
class Augment:
    """Sub-trajectory augmentation, off by default (the paper has none); also the run config's
    ``data.augment``. ``strides``: frame steps drawn uniformly (a stride of k is a k times faster
    drive through the same street); ``reverse``: the probability of playing a sub-trajectory
    backwards; ``mirror``: of flipping it left-right (pose x -> -x: tx, ry and rz change sign).
    Speed from images cannot be memorised from what a street looks like when the same street
    passes at several speeds and directions."""

    strides: list[int] = field(default_factory=lambda: [1])
    reverse: float = 0.0
    mirror: float = 0.0

    @property
    def active(self) -> bool:
        return list(self.strides) != [1] or self.reverse > 0 or self.mirror > 0


class SubTrajectories(Dataset):
    def __init__(self, sequences: list[SequenceData], normalizer: Normalizer, per_sequence: int = 10, min_len: int = 5, max_len: int = 10, seed: int = 0,
                 augment: Augment | None = None):
        augment = augment or Augment()
        usable = [s for s in sequences if len(s.targets) >= min_len]
        if not usable:
            have = ", ".join(f"{s.name}: {len(s.targets) + 1} frames" for s in sequences)
            raise ValueError(f"no training sequence has the {min_len + 1} frames ({min_len} relative poses) a sub-trajectory of data.min_len="
                             f"{min_len} needs ({have}); lower data.min_len or give longer sequences")
        if any(int(k) < 1 for k in augment.strides):
            raise ValueError(f"augmentation strides must be positive frame steps, got {list(augment.strides)}")
        self.sequences, self.normalizer = usable, normalizer
        self.per_sequence, self.min_len, self.max_len, self.seed = per_sequence, min_len, max_len, seed
        self.augment = augment
        self._drawn_epoch, self._drawn = None, []
        self.set_epoch(0)

    def set_epoch(self, epoch: int) -> None:
        """Draw this epoch's samples into ``self.samples`` (for audits and tests)."""
        self.samples = self.draw(epoch)

    def draw(self, epoch: int) -> list[tuple]:
        """Samples (sequence, start, length, stride, reversed, mirrored, window) drawn from
        (seed, epoch): ``window`` poses are loaded from ``start``, of which the first ``length``
        train when the sample leads its batch. Without augmentation no extra numbers are drawn."""
        if self._drawn_epoch == epoch:
            return self._drawn
        rng = np.random.default_rng([self.seed, epoch])
        aug = self.augment
        samples = []
        for si, s in enumerate(self.sequences):
            for _ in range(self.per_sequence):
                stride = int(rng.choice(aug.strides)) if aug.active else 1
                stride = min(stride, len(s.targets) // self.min_len)
                window = min(self.max_len, len(s.targets) // stride)
                length = int(rng.integers(self.min_len, window + 1))
                start = int(rng.integers(0, len(s.targets) - window * stride + 1))
                flips = (bool(rng.random() < aug.reverse), bool(rng.random() < aug.mirror)) if aug.active else (False, False)
                samples.append((si, start, length, stride, *flips, window))
        order = rng.permutation(len(samples))
        self._drawn_epoch, self._drawn = epoch, [samples[i] for i in order]
        return self._drawn

    def __len__(self) -> int:
        return len(self.sequences) * self.per_sequence

    def __getitem__(self, key):
        """``key``: (epoch, i) from an EpochSampler, or i for the epoch of the last ``set_epoch``.
        Returns (images (W+1, 3, H, W), targets (W, 6), drawn length)."""
        epoch, i = key if isinstance(key, tuple) else (self._drawn_epoch, key)
        si, start, length, stride, backwards, mirrored, window = self.draw(epoch)[i]
        s = self.sequences[si]
        if stride == 1 and not backwards:
            frames, targets = s.frames[start : start + window + 1], s.targets[start : start + window].copy()
        else:
            idx = start + stride * np.arange(window + 1)
            idx = idx[::-1] if backwards else idx
            frames, targets = s.frames[idx], relative_targets(s.poses[idx])
        if mirrored:
            frames, targets = frames[:, :, ::-1], targets * MIRROR
        return self.normalizer(frames), torch.from_numpy(targets), length


class Windows(Dataset):
    """Consecutive windows of ``length`` relative poses over whole sequences (validation)."""

    def __init__(self, sequences: list[SequenceData], normalizer: Normalizer, length: int = 20):
        self.sequences, self.normalizer, self.length = sequences, normalizer, length
        self.items = [(si, st) for si, s in enumerate(sequences) for st in range(0, len(s.targets) - length + 1, length)]
        if not self.items:
            have = ", ".join(f"{s.name}: {len(s.targets) + 1} frames" for s in sequences) or "none"
            raise ValueError(f"validation sequences are shorter than the data.val_len={length} window ({have}); lower data.val_len "
                             "or validate on longer sequences")

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i: int):
        si, st = self.items[i]
        s = self.sequences[si]
        return self.normalizer(s.frames[st : st + self.length + 1]), torch.from_numpy(s.targets[st : st + self.length].copy())


def crop_collate(batch):
    """Stack samples cut to one length: the drawn length of the batch's first sample (training),
    or the shortest member's (validation windows carry no drawn length); never longer than any
    member holds."""
    n = min(t.shape[0] for _, t, *_ in batch)
    if len(batch[0]) == 3:
        n = min(n, int(batch[0][2]))
    return torch.stack([s[0][: n + 1] for s in batch]), torch.stack([s[1][:n] for s in batch])
