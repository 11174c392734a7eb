"""Training and validation samples: sub-trajectories of KITTI-layout sequences (paper Sec. IV-D).

Each epoch draws, for each training sequence, ``per_sequence`` sub-trajectories with a random
start and a random length in [min_len, max_len] relative poses, from a generator seeded by
(seed, epoch), so that a resumed run draws the same samples. A batch is cropped to its shortest
member. Validation uses each held-out sequence cut into consecutive windows.
"""

from dataclasses import dataclass

import numpy as np
import torch
from torch.utils.data import Dataset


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


class SubTrajectories(Dataset):
    def __init__(self, sequences: list[SequenceData], normalizer: Normalizer, per_sequence: int = 10, min_len: int = 5, max_len: int = 10, seed: int = 0):
        usable = [s for s in sequences if len(s.targets) >= min_len]
        if not usable:
            raise ValueError(f"no training sequence has the {min_len} relative poses a sub-trajectory needs")
        self.sequences, self.normalizer = usable, normalizer
        self.per_sequence, self.min_len, self.max_len, self.seed = per_sequence, min_len, max_len, seed
        self.set_epoch(0)

    def set_epoch(self, epoch: int) -> None:
        rng = np.random.default_rng([self.seed, epoch])
        samples = []
        for si, s in enumerate(self.sequences):
            for _ in range(self.per_sequence):
                length = int(rng.integers(self.min_len, min(self.max_len, len(s.targets)) + 1))
                start = int(rng.integers(0, len(s.targets) - length + 1))
                samples.append((si, start, length))
        order = rng.permutation(len(samples))
        self.samples = [samples[i] for i in order]

    def __len__(self) -> int:
        return len(self.samples)

    def __getitem__(self, i: int):
        si, start, length = self.samples[i]
        s = self.sequences[si]
        images = self.normalizer(s.frames[start : start + length + 1])
        return images, torch.from_numpy(s.targets[start : start + length].copy())


class Windows(Dataset):
    """Consecutive windows of ``length`` relative poses over whole sequences (validation)."""

    def __init__(self, sequences: list[SequenceData], normalizer: Normalizer, length: int = 20):
        self.sequences, self.normalizer, self.length = sequences, normalizer, length
        self.items = [(si, st) for si, s in enumerate(sequences) for st in range(0, len(s.targets) - length + 1, length)]
        if not self.items:
            raise ValueError(f"validation sequences are shorter than the {length}-frame window")

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i: int):
        si, st = self.items[i]
        s = self.sequences[si]
        return self.normalizer(s.frames[st : st + self.length + 1]), torch.from_numpy(s.targets[st : st + self.length].copy())


def crop_collate(batch):
    """Stack samples of different lengths by cropping each to the batch's shortest."""
    n = min(t.shape[0] for _, t in batch)
    return torch.stack([im[: n + 1] for im, _ in batch]), torch.stack([t[:n] for _, t in batch])
