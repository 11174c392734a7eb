"""TUM RGB-D: ``rgb.txt`` (time stamp and image path a line), ``groundtruth.txt`` (TUM poses of the
colour camera's optical centre), and the published intrinsics of the fr1, fr2 and fr3 cameras."""

import re
from pathlib import Path

import numpy as np

from ...io import FormatError, read_tum
from ...io.errors import read_text
from ..recording import Camera, ImageFiles, Recording, intrinsics, read_image, with_poses_at_frames

# fx, fy, cx, cy and OpenCV distortion (k1 k2 p1 p2 k3) of the colour cameras, from the data set's
# "file formats" page; fr3's images are already undistorted.
CAMERAS = {
    "fr1": ((517.3, 516.5, 318.6, 255.3), (0.2624, -0.9531, -0.0054, 0.0026, 1.1633)),
    "fr2": ((520.9, 521.0, 325.1, 249.7), (0.2312, -0.7849, -0.0033, -0.0001, 0.9172)),
    "fr3": ((535.4, 539.2, 320.1, 247.6), None),
}


def camera_of(folder: Path) -> str:
    m = re.search(r"freiburg([123])", folder.resolve().name)
    if not m:
        raise FormatError(folder, None, "cannot tell the camera (fr1, fr2 or fr3) from the folder name; pass camera='fr1' (--tum-camera)")
    return f"fr{m.group(1)}"


def read_rgb_list(path: Path) -> tuple[np.ndarray, list[str]]:
    """``rgb.txt`` (or ``depth.txt``): comment lines start with ``#``; stamps must not decrease."""
    stamps, names = [], []
    for lineno, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 2:
            raise FormatError(path, lineno, f"expected a time stamp and an image path, found {len(fields)} fields")
        try:
            t = float(fields[0])
        except ValueError:
            raise FormatError(path, lineno, f"{fields[0]!r} is not a time stamp") from None
        if stamps and t < stamps[-1]:
            raise FormatError(path, lineno, "time stamps must not decrease")
        stamps.append(t)
        names.append(fields[1])
    if not stamps:
        raise FormatError(path, None, "lists no images")
    return np.array(stamps), names


def read_tum_rgbd(folder, camera: str | None = None, max_gap: float = 0.05, need_poses: bool = True) -> Recording:
    """A sequence folder (``rgbd_dataset_freiburg1_xyz``). Ground truth (100 Hz) is interpolated to the
    image times where two samples at most ``max_gap`` s apart bracket them; other frames are dropped."""
    folder = Path(folder)
    stamps, names = read_rgb_list(folder / "rgb.txt")
    paths = tuple(folder / n for n in names)
    camera = camera or camera_of(folder)
    if camera not in CAMERAS:
        raise ValueError(f"TUM camera must be one of {', '.join(CAMERAS)}, got {camera!r}")
    (fx, fy, cx, cy), dist = CAMERAS[camera]
    size = read_image(paths[0]).shape[:2]
    rec = Recording(ImageFiles(paths), stamps, Camera(intrinsics(fx, fy, cx, cy), size, None if dist is None else np.array(dist)),
                    source=f"{folder} (TUM RGB-D, {camera})")
    gt_path = folder / "groundtruth.txt"
    if not gt_path.is_file():
        if need_poses:
            raise FormatError(gt_path, None, "no ground truth (pass need_poses=False to read the images alone)")
        return rec
    gt = read_tum(gt_path)
    return with_poses_at_frames(rec, gt.stamps, gt.poses, max_gap, str(gt_path))
