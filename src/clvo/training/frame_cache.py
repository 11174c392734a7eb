"""Frames as the models see them (``recordings.frames``), cached as one memory-mapped uint8 array
per sequence.

The cache file is keyed by the frame spec (size, fit, colour), by the image files' names, sizes
and times, and by the frame path's version, so a changed data set (or a changed decoder) is
decoded again; epochs after the first never decode a PNG.
"""

import hashlib
import os
from pathlib import Path

import numpy as np

from ..recordings.frames import FrameSpec, model_input

FRAME_PATH_VERSION = 2  # 2: files decoded by recording.read_image, as every other reader of frames decodes them


def spec_tags(spec: FrameSpec, camera=None) -> list[str]:
    """What sets the frames apart beyond their size: grey, a crop (a resize, the default, has no
    tag), the exposure they are brought to, and the window of a ``camera`` (``recording.Camera``)
    brought into ``data.fov``."""
    tags = [t for t, on in (("grey", spec.grey), ("crop", spec.fit == "crop")) if on]
    if spec.exposure is not None:
        tags.append(f"exp{spec.exposure:.4f}")
    if camera is not None and (win := spec.window(camera.size, camera.K)) != spec.window(camera.size):
        top, left, (h, w) = win
        padded = top < 0 or left < 0 or top + h > camera.size[0] or left + w > camera.size[1]
        tags.append(f"fov{top}_{left}_{h}x{w}" + (f"_{spec.fov_pad}" if padded else ""))
    return tags


def cache_key(files: list[Path], spec: FrameSpec, camera=None) -> str:
    h = hashlib.sha1(f"{spec.height}x{spec.width}{''.join('|' + t for t in spec_tags(spec, camera))}|v{FRAME_PATH_VERSION}".encode())
    for f in files:
        st = f.stat()
        h.update(f"{f.resolve()}|{st.st_size}|{st.st_mtime_ns}".encode())
    return h.hexdigest()[:16]


def cached_frames(files: list[Path], spec: FrameSpec, cache_dir: str | Path, name: str, progress: bool = True, camera=None) -> np.ndarray:
    """(N, H, W, 3) uint8 memory map of the frames made as ``spec`` says, built on first use; with
    the images' ``camera`` (``recording.Camera``), a field of view outside ``data.fov`` is brought
    into it."""
    from tqdm import tqdm

    from ..recordings.recording import read_image

    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    height, width = spec.height, spec.width
    tag = "".join("_" + t for t in spec_tags(spec, camera))
    path = cache_dir / f"{name}_{height}x{width}{tag}_{cache_key(files, spec, camera)}.npy"
    if not path.exists():
        tmp = path.with_suffix(f".tmp{os.getpid()}.npy")
        arr = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.uint8, shape=(len(files), height, width, 3))
        try:
            size = None
            for i, f in enumerate(tqdm(files, desc=f"caching {name}", unit="frame", disable=not progress, mininterval=1.0)):
                img = read_image(f)
                if size is None:
                    size = img.shape[:2]
                elif img.shape[:2] != size:
                    from ..io import FormatError

                    raise FormatError(f, None, f"is {img.shape[1]}x{img.shape[0]}, but {files[0].name} is {size[1]}x{size[0]} "
                                      "(the images of one sequence must share a size)")
                arr[i] = model_input(img, spec, None if camera is None else camera.K)
            arr.flush()
            del arr
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    return np.load(path, mmap_mode="r")


def channel_stats(arrays: list[np.ndarray], chunk: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel mean and std in [0, 1] over all frames of all arrays."""
    s = np.zeros(3)
    sq = np.zeros(3)
    n = 0
    for a in arrays:
        for i in range(0, len(a), chunk):
            x = np.asarray(a[i : i + chunk], dtype=np.float64) / 255.0
            s += x.sum((0, 1, 2))
            sq += (x * x).sum((0, 1, 2))
            n += x.shape[0] * x.shape[1] * x.shape[2]
    mean = s / n
    return mean.astype(np.float32), np.sqrt(np.maximum(sq / n - mean**2, 1e-12)).astype(np.float32)
