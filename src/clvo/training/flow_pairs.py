"""Optical-flow pairs for pretraining and evaluating the flow networks: KITTI flow PNGs, a frame
pair cache at the network's input size, and augmentation that keeps the flow exact.

A pair k of a KITTI-layout sequence is ``image_2/k.png``, ``image_2/(k+1).png`` and
``flow/k.png`` (forward flow, KITTI's encoding: u, v = (R, G - 2^15) / 64, B = valid), as
``clvo synth --flow`` writes them.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset


def read_kitti_flow(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(flow (H, W, 2) float32 pixels, valid (H, W) bool) from a KITTI flow PNG."""
    import cv2

    enc = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if enc is None or enc.ndim != 3 or enc.dtype != np.uint16:
        raise ValueError(f"{path}: not a KITTI flow PNG (16-bit, 3 channels)")
    flow = (np.stack([enc[..., 2], enc[..., 1]], -1).astype(np.float32) - 2.0**15) / 64.0
    valid = enc[..., 0] > 0
    flow[~valid] = 0.0
    return flow, valid


def downsample_flow(flow: np.ndarray, valid: np.ndarray, factor: int) -> tuple[np.ndarray, np.ndarray]:
    """Flow of images box-filtered by an integer ``factor``: the mean of each block's flows,
    over ``factor``, valid where the whole block is."""
    if factor == 1:
        return flow, valid
    H, W = valid.shape
    if H % factor or W % factor:
        raise ValueError(f"flow {H}x{W} does not divide by {factor}")
    f = flow.reshape(H // factor, factor, W // factor, factor, 2).mean((1, 3)) / factor
    v = valid.reshape(H // factor, factor, W // factor, factor).all((1, 3))
    return np.where(v[..., None], f, 0.0).astype(np.float32), v


def downsample_image(img: np.ndarray, factor: int) -> np.ndarray:
    if factor == 1:
        return img
    H, W = img.shape[:2]
    return img.reshape(H // factor, factor, W // factor, factor, -1).mean((1, 3)).round().astype(np.uint8)


@dataclass
class FlowPairSet:
    """Every pair of some sequences at one size: images (N, 2, H, W, 3) uint8, flow (N, H, W, 2)
    float32 and valid (N, H, W) bool, with the (sequence, frame) of each pair."""

    images: np.ndarray
    flow: np.ndarray
    valid: np.ndarray
    index: list[tuple[str, int]]

    def __len__(self) -> int:
        return len(self.index)


def load_flow_pairs(root: str | Path, sequences: list[str], height: int, width: int, cache_dir: str | Path | None = None,
                    progress: bool = True, max_pairs: int = 0) -> FlowPairSet:
    """Pairs of ``root``'s sequences box-filtered to ``height`` x ``width`` (an integer factor of
    the rendered size), cached as .npy files in ``cache_dir`` keyed by the source files' sizes and
    times, so that a second run reads them memory-mapped."""
    import hashlib
    import json
    import os
    import shutil

    root = Path(root)
    items = []
    for name in sequences:
        d = root / "sequences" / name
        if not (d / "flow").is_dir():
            raise FileNotFoundError(f"{d / 'flow'}: no flow ground truth (render it with clvo synth --flow)")
        ks = sorted(int(p.stem) for p in (d / "flow").glob("*.png"))
        items += [(name, k) for k in ks]
    if max_pairs:
        items = items[:max_pairs]
    if not items:
        raise ValueError(f"{root}: no flow pairs in sequences {sequences}")
    key = None
    if cache_dir is not None:
        h = hashlib.sha256(json.dumps([str(root.resolve()), sequences, height, width, max_pairs]).encode())
        for name in sequences:
            for p in sorted((root / "sequences" / name / "flow").glob("*.png"))[:: max(1, len(items) // 50)]:
                st = p.stat()
                h.update(f"{p.name}{st.st_size}{st.st_mtime_ns}".encode())
        key = Path(cache_dir) / f"flowpairs_{h.hexdigest()[:16]}"
        if (key / "done").exists():
            return _cached(key)
    shapes = {"images": ((len(items), 2, height, width, 3), np.uint8), "flow": ((len(items), height, width, 2), np.float32),
              "valid": ((len(items), height, width), bool)}
    if key is not None:  # written straight into the cache files: memory does not grow with the number of pairs
        partial = key.with_name(f"{key.name}.partial{os.getpid()}")  # one per builder: two runs may build the same cache
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir(parents=True)
        arrays = {n: np.lib.format.open_memmap(partial / f"{n}.npy", mode="w+", dtype=t, shape=sh) for n, (sh, t) in shapes.items()}
    else:
        arrays = {n: np.empty(sh, t) for n, (sh, t) in shapes.items()}
    images, flow, valid = arrays["images"], arrays["flow"], arrays["valid"]
    try:
        _fill(root, items, height, width, images, flow, valid, progress)
    except BaseException:
        if key is not None:
            del images, flow, valid, arrays
            shutil.rmtree(partial, ignore_errors=True)
        raise
    if key is None:
        return FlowPairSet(images, flow, valid, items)
    for a in arrays.values():
        a.flush()
    del images, flow, valid, arrays
    (partial / "index.json").write_text(json.dumps(items))
    (partial / "done").write_text("")
    if key.exists() and not (key / "done").exists():  # left half-built by a run that was killed
        shutil.rmtree(key, ignore_errors=True)
    try:
        partial.rename(key)
    except OSError:  # another process finished the same cache first: its files are the same pairs
        shutil.rmtree(partial, ignore_errors=True)
        if not (key / "done").exists():
            raise
    return _cached(key)


def _cached(key: Path) -> FlowPairSet:
    """A finished cache folder's pairs, memory-mapped."""
    import json

    index = [tuple(x) for x in json.loads((key / "index.json").read_text())]
    return FlowPairSet(*(np.load(key / f"{n}.npy", mmap_mode="r") for n in ("images", "flow", "valid")), index)


def _fill(root: Path, items, height: int, width: int, images, flow, valid, progress: bool) -> None:
    from tqdm import tqdm

    from ..recordings.frames import rgb
    from ..recordings.recording import read_image

    for i, (name, k) in enumerate(tqdm(items, desc="flow pairs", unit="pair", disable=not progress, mininterval=1.0)):
        d = root / "sequences" / name
        f, v = read_kitti_flow(d / "flow" / f"{k:06d}.png")
        factor = f.shape[0] // height
        if factor < 1 or f.shape[0] != factor * height or f.shape[1] != factor * width:
            raise ValueError(f"{d / 'flow' / f'{k:06d}.png'}: {f.shape[0]}x{f.shape[1]} is not an integer multiple of {height}x{width}")
        flow[i], valid[i] = downsample_flow(f, v, factor)
        for j in (0, 1):
            p = d / "image_2" / f"{k + j:06d}.png"
            images[i, j] = downsample_image(rgb(read_image(p)), factor)


class ConcatRows:
    """The rows of several arrays (memory maps) read as one, without copying them into memory:
    ``x[i]`` is one row, ``x[index_array]`` stacks the rows asked for."""

    def __init__(self, parts: list):
        self.parts = parts
        self.starts = np.cumsum([0] + [len(p) for p in parts])

    def __len__(self) -> int:
        return int(self.starts[-1])

    def __getitem__(self, i):
        if isinstance(i, (int, np.integer)):
            if not -len(self) <= i < len(self):
                raise IndexError(f"row {i} of {len(self)}")
            i = int(i) % len(self)
            j = int(np.searchsorted(self.starts, i, side="right")) - 1
            return self.parts[j][i - self.starts[j]]
        return np.stack([self[int(k)] for k in np.arange(len(self))[i]])


def concat_pairs(sets: list[FlowPairSet]) -> FlowPairSet:
    """Several sets as one, each read from where it lies (its cache's memory map)."""
    if len(sets) == 1:
        return sets[0]
    return FlowPairSet(ConcatRows([s.images for s in sets]), ConcatRows([s.flow for s in sets]), ConcatRows([s.valid for s in sets]),
                       [x for s in sets for x in s.index])


@dataclass
class FlowAugment:
    """Augmentation that keeps the ground truth exact (FlowNet trained with photometric and
    geometric augmentation): a left-right flip of both images (u -> -u); an integer shift of the
    second image by up to ``shift`` pixels (the flow shifts by as much; pixels that then land
    outside the image turn invalid); brightness, contrast, gamma and colour changes shared by the
    pair with a small difference between its two images; and Gaussian noise."""

    flip: float = 0.5
    shift: int = 4
    brightness: float = 0.1
    contrast: float = 0.3
    gamma: float = 0.3
    colour: float = 0.1
    pair_difference: float = 0.02
    noise: float = 0.02


class FlowPairs(Dataset):
    """Samples of a FlowPairSet: (images (3, 2, H, W) float32 0..255, flow (2, H, W), valid (H, W))
    in NVIDIA's layout. ``sample(i, key)`` augments from a generator seeded by ``key`` (training
    passes (seed, epoch, draw), so a resumed run draws the same samples); indexing gives pair i
    as it is when there is no augmentation, else augmented with key (seed, i)."""

    def __init__(self, pairs: FlowPairSet, augment: FlowAugment | None = None, seed: int = 0):
        self.pairs, self.augment, self.seed = pairs, augment, seed

    def __len__(self) -> int:
        return len(self.pairs)

    def __getitem__(self, i: int):
        return self.sample(i, (self.seed, i))

    def sample(self, i: int, key: tuple[int, ...]):
        """Pair ``i``, augmented from a generator seeded by ``key``."""
        img = np.array(self.pairs.images[i], np.float32)  # (2, H, W, 3)
        flow = np.array(self.pairs.flow[i])
        valid = np.array(self.pairs.valid[i])
        if self.augment is not None:
            img, flow, valid = augment_pair(img, flow, valid, self.augment, np.random.default_rng(list(key)))
        images = torch.from_numpy(np.ascontiguousarray(img.transpose(3, 0, 1, 2)))
        return images, torch.from_numpy(np.ascontiguousarray(flow.transpose(2, 0, 1))), torch.from_numpy(valid)


def augment_pair(img: np.ndarray, flow: np.ndarray, valid: np.ndarray, a: FlowAugment, rng: np.random.Generator):
    H, W = valid.shape
    if rng.random() < a.flip:
        img, flow, valid = img[:, :, ::-1], flow[:, ::-1] * np.array([-1.0, 1.0], np.float32), valid[:, ::-1]
    if a.shift:
        dx, dy = (int(v) for v in rng.integers(-a.shift, a.shift + 1, 2))
        ys = np.clip(np.arange(H) + dy, 0, H - 1)
        xs = np.clip(np.arange(W) + dx, 0, W - 1)
        img = img.copy()
        img[1] = img[1][ys][:, xs]  # img2'(x) = img2(x + d): the flow to it is flow - d
        flow = flow - np.array([dx, dy], np.float32)
        v, u = np.mgrid[0:H, 0:W]
        tx, ty = u + flow[..., 0], v + flow[..., 1]
        valid = valid & (tx >= 0) & (tx <= W - 1) & (ty >= 0) & (ty <= H - 1)
    x = img / 255.0
    contrast = 1 + rng.uniform(-a.contrast, a.contrast)
    gamma = np.exp(rng.uniform(-a.gamma, a.gamma))
    colour = 1 + rng.uniform(-a.colour, a.colour, 3)
    bright = rng.uniform(-a.brightness, a.brightness)
    out = []
    for j in (0, 1):
        d = rng.uniform(-a.pair_difference, a.pair_difference, 4)
        y = np.clip((x[j] - 0.5) * (contrast + d[0]) + 0.5 + bright + d[1], 0, 1) ** (gamma * (1 + d[2]))
        y = y * colour * (1 + d[3]) + rng.normal(0, a.noise, y.shape)
        out.append(np.clip(y, 0, 1) * 255.0)
    flow = np.where(valid[..., None], flow, 0.0)
    return np.stack(out).astype(np.float32), flow.astype(np.float32), valid
