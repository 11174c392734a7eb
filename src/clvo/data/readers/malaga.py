"""Málaga urban data set extracts (``malaga-urban-dataset-extract-NN``): rectified stereo pairs
``img_CAMERA1_<unix time>_left.jpg`` / ``_right.jpg``, the rectified calibration
``camera_params_rectified_*.txt`` (MRPT's INI layout), and ``*_all-sensors_GPS.txt``.

There is no ground truth: the GPS track, in local metric coordinates, is kept for
``clvo metrics --gps``. As in the paper, images can be cropped to KITTI's aspect.
"""

import re
from pathlib import Path

import numpy as np

from ...io import FormatError
from ...io.errors import read_text
from ..recording import Camera, ImageFiles, Recording, intrinsics, read_image

NAME = re.compile(r"img_CAMERA1_(\d+(?:\.\d+)?)_(left|right)\.(jpg|png)$", re.IGNORECASE)
KITTI_ASPECT = 1241 / 376


def one(folder: Path, pattern: str, what: str) -> Path:
    found = sorted(folder.glob(pattern))
    if len(found) != 1:
        raise FormatError(folder, None, f"expected one {what} ({pattern}), found {len(found)}")
    return found[0]


def read_calibration(path: Path) -> tuple[np.ndarray, tuple[int, int], float]:
    """Left K, (H, W) and the stereo baseline in metres from ``[CAMERA_PARAMS_LEFT]`` and
    ``[CAMERA_PARAMS_LEFT2RIGHT_POSE] translation_only``."""
    sections: dict[str, dict[str, tuple[str, int]]] = {}
    current = None
    for lineno, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.split("//")[0].split("#")[0].strip()
        if not line:
            continue
        if line.startswith("[") and line.endswith("]"):
            current = sections.setdefault(line[1:-1].strip(), {})
        elif "=" in line and current is not None:
            key, value = (s.strip() for s in line.split("=", 1))
            current[key] = (value, lineno)

    def number(section: str, key: str, count: int | None = None):
        if key not in sections.get(section, {}):
            raise FormatError(path, None, f"has no {key} in [{section}]")
        value, lineno = sections[section][key]
        try:
            nums = [float(v) for v in value.strip("[]").replace(";", " ").split()]
        except ValueError:
            raise FormatError(path, lineno, f"{key} = {value!r} is not a number or a list of numbers") from None
        if count is not None and len(nums) != count:
            raise FormatError(path, lineno, f"{key} needs {count} numbers, found {len(nums)}")
        return nums if count else nums[0]

    left = "CAMERA_PARAMS_LEFT"
    w, h = (int(v) for v in number(left, "resolution", 2))
    K = intrinsics(number(left, "fx"), number(left, "fy"), number(left, "cx"), number(left, "cy"))
    baseline = float(np.linalg.norm(number("CAMERA_PARAMS_LEFT2RIGHT_POSE", "translation_only", 3)))
    return K, (h, w), baseline


def read_gps(path: Path) -> np.ndarray:
    """(M, 4) ``t east north up`` in metres from the first fix. Columns are found by the ``%`` header's
    names: the file's own ``Local_X/Y/Z`` where present, else ``Lat``/``Lon``/``Alt`` (radians in the
    published files; degrees are recognised by their range) through WGS84."""
    from ...evaluation.gps import geodetic_to_enu

    header, rows, lines = None, [], []
    for lineno, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("%"):
            header = [h.lower() for h in line.lstrip("%").split()]
            continue
        try:
            rows.append([float(v) for v in line.split()])
        except ValueError:
            raise FormatError(path, lineno, "not a row of numbers") from None
        if len(rows[-1]) != len(rows[0]):
            raise FormatError(path, lineno, f"{len(rows[-1])} columns, but earlier lines have {len(rows[0])}")
        lines.append(lineno)
    if header is None or not rows:
        raise FormatError(path, None, "needs a '%' header line naming its columns and at least one fix")
    v = np.array(rows)
    col = {name: i for i, name in enumerate(header[: v.shape[1]])}
    if "time" not in col:
        raise FormatError(path, None, f"header has no Time column ({' '.join(header)})")
    t = v[:, col["time"]]
    if "fix" in col:
        ok = v[:, col["fix"]] > 0
        v, t = v[ok], t[ok]
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        raise FormatError(path, int(lines[back[0] + 1]), "time stamps must increase")
    local = [next((col[k] for k in (f"local_{a}", f"local{a}") if k in col), None) for a in "xyz"]
    if all(c is not None for c in local):
        xyz = v[:, local] - v[0, local]
    elif all(k in col for k in ("lat", "lon", "alt")):
        lat, lon, alt = v[:, col["lat"]], v[:, col["lon"]], v[:, col["alt"]]
        if np.abs(lat).max() <= np.pi / 2 and np.abs(lon).max() <= np.pi:
            lat, lon = np.degrees(lat), np.degrees(lon)
        xyz = geodetic_to_enu(lat, lon, alt)
    else:
        raise FormatError(path, None, f"header names neither Local_X/Y/Z nor Lat/Lon/Alt ({' '.join(header)})")
    return np.column_stack([t, xyz])


def kitti_crop(size: tuple[int, int]) -> tuple[int, int, tuple[int, int]]:
    """(top, left, (H, W)): the centred band of KITTI's aspect (1241:376) of an image of ``size``."""
    h, w = size
    ch = min(h, int(round(w / KITTI_ASPECT)))
    return (h - ch) // 2, 0, (ch, w)


def read_malaga(folder, crop_to_kitti: bool = True) -> Recording:
    folder = Path(folder)
    images_dir = one(folder, "*_Images", "image folder")
    pairs: dict[str, dict[str, Path]] = {}
    for p in images_dir.iterdir():
        m = NAME.match(p.name)
        if m:
            pairs.setdefault(m.group(1), {})[m.group(2).lower()] = p
    if not pairs:
        raise FormatError(images_dir, None, "holds no img_CAMERA1_<time>_left.jpg images")
    lonely = [k for k, v in pairs.items() if len(v) != 2]
    if lonely:
        side = next(iter(pairs[lonely[0]]))
        raise FormatError(pairs[lonely[0]][side], None, f"has no {'right' if side == 'left' else 'left'} partner ({len(lonely)} unpaired images)")
    keys = sorted(pairs, key=float)
    stamps = np.array([float(k) for k in keys])
    K, size, baseline = read_calibration(one(folder, "camera_params_rectified*.txt", "rectified calibration file"))
    left = tuple(pairs[k]["left"] for k in keys)
    found = read_image(left[0]).shape[:2]
    if found != size:
        raise FormatError(left[0], None, f"is {found[1]}x{found[0]} but the calibration is for {size[1]}x{size[0]}")
    rec = Recording(ImageFiles(left), stamps, Camera(K, size), right=ImageFiles(tuple(pairs[k]["right"] for k in keys)),
                    baseline=baseline, gps=read_gps(one(folder, "*_GPS.txt", "GPS file")), source=f"{folder} (Malaga)")
    if crop_to_kitti:
        rec.notes.append("crop to KITTI's aspect: {2[1]}x{2[0]} from row {0}".format(*kitti_crop(size)))
        rec.crop = kitti_crop(size)
    return rec
