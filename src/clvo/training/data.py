"""Sequences, the frame cache and normalisation for a training run."""

import numpy as np

from ..data.cache import cached_frames, channel_stats
from ..data.kitti import find_sequence, relative_targets
from ..data.subtrajectories import Normalizer, SequenceData


def load_sequences(root: str, names: list[str], height: int, width: int, camera: str, cache_dir: str, progress: bool = True) -> list[SequenceData]:
    out = []
    for name in names:
        files = find_sequence(root, name, camera)
        frames = cached_frames(files.images, height, width, cache_dir, f"{name}", progress)
        out.append(SequenceData(name, frames, relative_targets(files.poses), files.poses))
    return out


def fit_normalizer(train: list[SequenceData], use_std: bool) -> Normalizer:
    mean, std = channel_stats([s.frames for s in train])
    return Normalizer(mean, std if use_std else None)


def mean_motion(train: list[SequenceData]) -> np.ndarray:
    return np.concatenate([s.targets for s in train]).mean(0)
