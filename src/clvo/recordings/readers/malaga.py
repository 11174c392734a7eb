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
from ...io.gps import read_malaga_gps
from ..recording import Camera, ImageFiles, Recording, intrinsics, read_image

NAME = re.compile(r"img_CAMERA1_(\d+(?:\.\d+)?)_(left|right)\.(jpg|png)$", re.IGNORECASE)
KITTI_ASPECT = 1241 / 376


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

    # The extracts' files name their sections [CAMERA_PARAMS_LEFT] or [CAMERA_LEFT], and give the
    # right camera's offset as translation_only or as the first three numbers of pose_quaternion.
    left = next((s for s in ("CAMERA_PARAMS_LEFT", "CAMERA_LEFT") if s in sections), "CAMERA_PARAMS_LEFT")
    pose = next((s for s in ("CAMERA_PARAMS_LEFT2RIGHT_POSE", "CAMERA_LEFT2RIGHT_POSE") if s in sections), "CAMERA_PARAMS_LEFT2RIGHT_POSE")
    w, h = (int(v) for v in number(left, "resolution", 2))
    K = intrinsics(number(left, "fx"), number(left, "fy"), number(left, "cx"), number(left, "cy"))
    offset = number(pose, "translation_only", 3) if "translation_only" in sections.get(pose, {}) else number(pose, "pose_quaternion", 7)[:3]
    return K, (h, w), float(np.linalg.norm(offset))


def kitti_crop(size: tuple[int, int]) -> tuple[int, int, tuple[int, int]]:
    """(top, left, (H, W)): the centred band of KITTI's aspect (1241:376) of an image of ``size``."""
    h, w = size
    ch = min(h, int(round(w / KITTI_ASPECT)))
    return (h - ch) // 2, 0, (ch, w)


def pick(folder: Path, pattern: str, what: str, resolution: str) -> Path:
    """The one file or folder matching ``pattern``, or among several the one of ``resolution`` (the
    extracts ship 800x600 and 1024x768 side by side)."""
    found = sorted(folder.glob(pattern))
    several = len(found) > 1
    if several:
        found = [p for p in found if resolution in p.name] or found
    if len(found) != 1:
        names = ", ".join(p.name for p in found) or "none"
        raise FormatError(folder, None, f"expected one {what} ({pattern}){' of ' + resolution if several else ''}, found {names}")
    return found[0]


def read_malaga(folder, crop_to_kitti: bool = True, resolution: str = "1024x768") -> Recording:
    """An extract; unpaired images (a few extracts have frames of one side only) are dropped and counted."""
    folder = Path(folder)
    images_dir = pick(folder, "*_Images", "image folder", resolution)
    pairs: dict[str, dict[str, Path]] = {}
    for p in images_dir.iterdir():
        m = NAME.match(p.name)
        if m:
            pairs.setdefault(m.group(1), {})[m.group(2).lower()] = p
    if not pairs:
        raise FormatError(images_dir, None, "holds no img_CAMERA1_<time>_left.jpg images")
    lonely = sorted(k for k, v in pairs.items() if len(v) != 2)
    keys = sorted((k for k in pairs if k not in lonely), key=float)
    if not keys:
        raise FormatError(images_dir, None, "holds no left/right image pair")
    stamps = np.array([float(k) for k in keys])
    K, size, baseline = read_calibration(pick(folder, "camera_params_rectified*.txt", "rectified calibration file", resolution))
    left = tuple(pairs[k]["left"] for k in keys)
    found = read_image(left[0]).shape[:2]
    if found != size:
        raise FormatError(left[0], None, f"is {found[1]}x{found[0]} but the calibration is for {size[1]}x{size[0]}")
    rec = Recording(ImageFiles(left), stamps, Camera(K, size), right=ImageFiles(tuple(pairs[k]["right"] for k in keys)),
                    baseline=baseline, gps=read_malaga_gps(pick(folder, "*_GPS.txt", "GPS file", resolution)), source=f"{folder} (Malaga)",
                    dropped=len(lonely))
    if lonely:
        side = next(iter(pairs[lonely[0]]))
        rec.notes.append(f"dropped {len(lonely)} unpaired image(s), the first {pairs[lonely[0]][side].name}")
    if crop_to_kitti:
        rec.notes.append("crop to KITTI's aspect: {2[1]}x{2[0]} from row {0}".format(*kitti_crop(size)))
        rec.crop = kitti_crop(size)
    return rec
