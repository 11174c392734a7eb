"""Sequences, the frame cache and normalisation for a training run."""

import numpy as np

from ..recordings.frames import FrameSpec
from ..recordings.readers.kitti import find_sequence, sequence_camera
from .frame_cache import cached_frames, channel_stats
from .subtrajectories import Normalizer, SequenceData, relative_targets


def load_sequences(root: str, names: list[str], spec: FrameSpec, camera: str, cache_dir: str, progress: bool = True) -> list[SequenceData]:
    out = []
    for name in names:
        files = find_sequence(root, name, camera)
        frames = cached_frames(files.images, spec, cache_dir, name, progress, field_of_view_camera(files, spec))
        out.append(SequenceData(name, frames, relative_targets(files.poses), files.poses))
    return out


def field_of_view_camera(files, spec: FrameSpec):
    """The intrinsics a ``data.fov`` spec cuts a sequence's frames by (``calib.txt``'s), None without
    ``data.fov``; a warning names a sequence that has none, whose frames are then used as they come."""
    if spec.fov is None:
        return None
    cam = sequence_camera(files)
    if cam is None:
        import warnings

        warnings.warn(f"{files.images[0].parent}: no calib.txt line for these images, so data.fov cannot cut them: used as they come",
                      stacklevel=2)
    return cam


def frame_record(root: str, names: list[str], spec: FrameSpec, camera: str) -> dict:
    """How each sequence's frames became the model's input, for a run's ``frames.json``: the
    source size (KITTI has 1241x376, 1242x375 and 1226x370), the fit and its window (top, left,
    height, width) of the source, the resize factors (y, x) from the window to the input, and
    the focal lengths (fx, fy) and principal point (cx, cy) in input pixels where ``calib.txt``
    gives them. The model reads pixels only; this is what a reader needs to compare runs across
    cameras."""
    from ..recordings.recording import read_image

    out = {}
    for name in names:
        files = find_sequence(root, name, camera, need_poses=False)
        h, w = read_image(files.images[0]).shape[:2]
        cam = sequence_camera(files)
        top, left, (ch, cw) = spec.window((h, w), None if cam is None else cam.K)
        entry = {"source": [h, w], "input": [spec.height, spec.width], "fit": spec.fit, "window": [top, left, ch, cw],
                 "scale": [spec.height / ch, spec.width / cw], "focal_px_at_input": None, "principal_px_at_input": None}
        if cam is not None:
            K = spec.camera(cam).K
            entry["focal_px_at_input"] = [float(K[0, 0]), float(K[1, 1])]
            entry["principal_px_at_input"] = [float(K[0, 2]), float(K[1, 2])]
        out[name] = entry
    return out


def fit_normalizer(train: list[SequenceData], use_std: bool) -> Normalizer:
    mean, std = channel_stats([s.frames for s in train])
    return Normalizer(mean, std if use_std else None)


def mean_motion(train: list[SequenceData]) -> np.ndarray:
    return np.concatenate([s.targets for s in train]).mean(0)


def tail_cut(n: int, share: float, min_frames: int = 2) -> int:
    """Frames of an ``n``-frame training sequence that stay for training when its last ``share``
    (at least ``min_frames``) validates; all ``n`` when ``share`` is 0."""
    return n - max(min_frames, int(round(n * share))) if share > 0 else n


def split_tails(train: list[SequenceData], share: float, min_frames: int = 2) -> tuple[list[SequenceData], list[SequenceData]]:
    """(heads, tails): the last ``share`` of each training sequence becomes a validation sequence
    named ``NN-tail``; head and tail share no frame, so no validation frame is ever trained on."""
    if share <= 0:
        return train, []
    heads, tails = [], []
    for s in train:
        n = len(s.frames)
        cut = tail_cut(n, share, min_frames)
        if cut < min_frames:
            raise ValueError(f"sequence {s.name}: {n} frames are too few to hold back a validation tail of {share:.0%}")
        heads.append(SequenceData(s.name, s.frames[:cut], s.targets[: cut - 1], s.poses[:cut]))
        tails.append(SequenceData(f"{s.name}-tail", s.frames[cut:], s.targets[cut:], s.poses[cut:]))
    return heads, tails
