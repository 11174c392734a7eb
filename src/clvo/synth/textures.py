"""Procedural textures in metres of surface: multi-octave noise, bricks, windows, tiles, stripes.

All functions take float32 arrays of surface coordinates and return float32 intensities or RGB;
noise is read bilinearly from small periodic tiles, so every scale from centimetres to metres
carries texture for optical flow.
"""

import numpy as np

TILE = 256


def make_tiles(rng: np.random.Generator, count: int = 4) -> np.ndarray:
    """(count, TILE + 1, TILE + 1) periodic value-noise tiles, zero mean, unit std, lightly
    smoothed; the last row and column repeat the first so that lookups need no wrap-around."""
    from scipy.ndimage import gaussian_filter

    t = rng.normal(size=(count, TILE, TILE)).astype(np.float32)
    t = np.stack([gaussian_filter(x, 0.7, mode="wrap") for x in t])
    t = (t - t.mean(axis=(1, 2), keepdims=True)) / t.std(axis=(1, 2), keepdims=True)
    return np.pad(t, ((0, 0), (0, 1), (0, 1)), mode="wrap").astype(np.float32)


def photo_tiles(files: list, rng: np.random.Generator, count: int = 4) -> np.ndarray:
    """Tiles as :func:`make_tiles` returns them, cut from the user's photos (``clvo synth
    --textures DIR``): a random grey TILE x TILE patch of a random photo for each, at a random
    scale, normalised to zero mean and unit std. The patches do not wrap seamlessly; their seams
    repeat with the tile period like any texture's."""
    import cv2

    out = np.empty((count, TILE, TILE), np.float32)
    for k in range(count):
        path = files[int(rng.integers(len(files)))]
        img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if img is None:
            from ..io import FormatError

            raise FormatError(path, None, "cannot be decoded as an image (--textures takes a folder of photos)")
        scale = rng.uniform(0.5, 1.0) * min(img.shape) / TILE
        if scale > 1:
            img = cv2.resize(img, (max(TILE, int(img.shape[1] / scale)), max(TILE, int(img.shape[0] / scale))), interpolation=cv2.INTER_AREA)
        if min(img.shape) < TILE:
            img = cv2.resize(img, (max(TILE, img.shape[1]), max(TILE, img.shape[0])), interpolation=cv2.INTER_LINEAR)
        y = int(rng.integers(img.shape[0] - TILE + 1))
        x = int(rng.integers(img.shape[1] - TILE + 1))
        t = img[y : y + TILE, x : x + TILE].astype(np.float32)
        out[k] = (t - t.mean()) / max(float(t.std()), 1e-3)
    return np.pad(out, ((0, 0), (0, 1), (0, 1)), mode="wrap").astype(np.float32)


def sample(tile: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Bilinear lookup of a periodic (padded) tile at texel coordinates (u, v)."""
    x0, y0 = np.floor(u), np.floor(v)
    fx, fy = u - x0, v - y0
    n = TILE + 1
    base = (y0.astype(np.int32) & (TILE - 1)) * n + (x0.astype(np.int32) & (TILE - 1))
    flat = tile.reshape(-1)
    a, b = np.take(flat, base), np.take(flat, base + 1)
    c, d = np.take(flat, base + n), np.take(flat, base + n + 1)
    ab = a + (b - a) * fx
    return ab + ((c + (d - c) * fx) - ab) * fy


def fade(footprint: np.ndarray, scale: float) -> np.ndarray:
    """1 where a pattern of period ``scale`` m is resolved, 0 where it is below a pixel of
    ``footprint`` metres (a cheap stand-in for mip-mapping)."""
    return np.clip(1.5 - footprint * (1.0 / scale), 0.0, 1.0)


def fbm(tiles: np.ndarray, u: np.ndarray, v: np.ndarray, fp: np.ndarray, scales=(0.03, 0.2, 1.5), weights=(0.5, 0.35, 0.35)) -> np.ndarray:
    """Multi-octave noise: octave k has texels of ``scales[k]`` metres, each from its own tile,
    faded out where its texels are smaller than the pixel footprint ``fp``."""
    out = np.zeros_like(u)
    for k, (s, w) in enumerate(zip(scales, weights)):
        out += (w * fade(fp, s)) * sample(tiles[k % len(tiles)], u * (1 / s) + 37.0 * k, v * (1 / s) + 11.0 * k)
    return out


def _frac(x: np.ndarray) -> np.ndarray:
    return x - np.floor(x)


def step(x: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """Pixel coverage of the region x > 0 for a pixel ``fp`` metres wide: a filtered step, so
    that pattern edges move smoothly between frames instead of jumping a pixel at a time."""
    return np.clip(x / fp + 0.5, 0.0, 1.0)


def box_coverage(x: np.ndarray, lo, hi, fp: np.ndarray) -> np.ndarray:
    """Pixel coverage of lo < x < hi."""
    return step(x - lo, fp) * step(hi - x, fp)


def bricks(u: np.ndarray, v: np.ndarray, fp: np.ndarray, length: float = 0.24, height: float = 0.075, mortar: float = 0.012) -> np.ndarray:
    """Brick coverage (1 on brick, 0 on mortar) in running bond."""
    row = np.floor(v / height)
    x = _frac(u / length + 0.5 * (row % 2)) * length
    y = _frac(v / height) * height
    return box_coverage(x, mortar, length, fp) * box_coverage(y, mortar, height, fp)


def window_grid(u: np.ndarray, v: np.ndarray, spacing, floor_height, width: float, height: float, sill: float, fp: np.ndarray):
    """(glass, frame) coverages of a facade with windows every ``spacing`` m and floors every
    ``floor_height`` m, the ground floor included."""
    fu = _frac(u / spacing) * spacing - 0.5 * (spacing - width)
    fv = _frac(v / floor_height) * floor_height - sill
    glass = box_coverage(fu, 0, width, fp) * box_coverage(fv, 0, height, fp)
    outer = box_coverage(fu, -0.08, width + 0.08, fp) * box_coverage(fv, -0.1, height + 0.08, fp)
    return glass, outer - glass


def tiles_pattern(u: np.ndarray, v: np.ndarray, size: float, joint: float, fp: np.ndarray) -> np.ndarray:
    """Tile coverage (0 in the joints) of a square grid."""
    return box_coverage(_frac(u / size) * size, joint, size, fp) * box_coverage(_frac(v / size) * size, joint, size, fp)


def stripes(x: np.ndarray, period: float, duty: float, fp: np.ndarray) -> np.ndarray:
    """Coverage of stripes [0, duty * period) repeating every ``period`` m."""
    return box_coverage(_frac(x / period) * period, 0.0, duty * period, fp)
