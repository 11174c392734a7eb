"""Decoded and resized frames, cached as one memory-mapped uint8 array per sequence.

The cache file is keyed by the target size and by the image files' names, sizes and times, so
a changed data set is decoded again; epochs after the first never decode a PNG.
"""

import hashlib
import os
from pathlib import Path

import numpy as np


def cache_key(files: list[Path], height: int, width: int) -> str:
    h = hashlib.sha1(f"{height}x{width}".encode())
    for f in files:
        st = f.stat()
        h.update(f"{f.resolve()}|{st.st_size}|{st.st_mtime_ns}".encode())
    return h.hexdigest()[:16]


def decode(path: Path) -> np.ndarray:
    """(H, W, 3) uint8 BGR; a file that does not decode (empty, truncated) is a FormatError naming it."""
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        from ..io import FormatError

        raise FormatError(path, None, "cannot be decoded as an image (empty, truncated or not an image); replace or remove it")
    return img


def load_frame(path: Path, height: int, width: int) -> np.ndarray:
    """One image as (H, W, 3) uint8 RGB at the model's size (grey images repeated to 3 channels)."""
    return model_input(decode(path), height, width)


def model_input(img: np.ndarray, height: int, width: int) -> np.ndarray:
    """A decoded BGR (or grey) image as the models see it: (H, W, 3) uint8 RGB, area-resampled."""
    import cv2

    if img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    if img.shape[:2] != (height, width):
        img = cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)
    return img[..., ::-1]


def cached_frames(files: list[Path], height: int, width: int, cache_dir: str | Path, name: str, progress: bool = True) -> np.ndarray:
    """(N, H, W, 3) uint8 memory map of the frames, built on first use."""
    from tqdm import tqdm

    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    path = cache_dir / f"{name}_{height}x{width}_{cache_key(files, height, width)}.npy"
    if not path.exists():
        tmp = path.with_suffix(f".tmp{os.getpid()}.npy")
        arr = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.uint8, shape=(len(files), height, width, 3))
        try:
            size = None
            for i, f in enumerate(tqdm(files, desc=f"caching {name}", unit="frame", disable=not progress, mininterval=1.0)):
                img = decode(f)
                if size is None:
                    size = img.shape[:2]
                elif img.shape[:2] != size:
                    from ..io import FormatError

                    raise FormatError(f, None, f"is {img.shape[1]}x{img.shape[0]}, but {files[0].name} is {size[1]}x{size[0]} "
                                      "(the images of one sequence must share a size)")
                arr[i] = model_input(img, height, width)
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
