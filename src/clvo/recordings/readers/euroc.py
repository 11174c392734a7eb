"""EuRoC MAV (ASL layout): ``mav0/cam0/data.csv`` and ``data/``, ``cam0/sensor.yaml`` (intrinsics,
radial-tangential distortion, T_BS camera-to-body) and ``state_groundtruth_estimate0/data.csv``
(body poses). Camera poses are T_WC = T_WB T_BS."""

from pathlib import Path

import numpy as np

from ...io import FormatError, read_euroc_csv
from ...io.errors import read_text
from ..recording import Camera, ImageFiles, Recording, intrinsics, with_poses_at_frames


def mav0(folder: Path) -> Path:
    for p in (folder, folder / "mav0"):
        if (p / "cam0").is_dir():
            return p
    raise FormatError(folder, None, "is not an EuRoC folder (expected mav0/cam0/ or cam0/ inside)")


def read_stamped_files(path: Path) -> tuple[np.ndarray, list[str]]:
    """``#timestamp [ns],filename`` rows; stamps in seconds, strictly increasing."""
    stamps, names = [], []
    for lineno, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        if len(fields) != 2:
            raise FormatError(path, lineno, f"expected 'timestamp [ns],filename', found {len(fields)} fields")
        if not fields[0].isdigit():
            raise FormatError(path, lineno, f"{fields[0]!r} is not a time stamp in nanoseconds")
        ns = int(fields[0])
        if stamps and ns <= stamps[-1]:
            raise FormatError(path, lineno, "time stamps must increase")
        stamps.append(ns)
        names.append(fields[1])
    if not stamps:
        raise FormatError(path, None, "lists no images")
    return np.array(stamps, dtype=np.int64) * 1e-9, names


def read_sensor_yaml(path: Path) -> tuple[Camera, np.ndarray]:
    """The camera (intrinsics, distortion, resolution) and its (4, 4) camera-to-body transform T_BS."""
    import yaml

    try:
        doc = yaml.safe_load(read_text(path).replace("%YAML:1.0", ""))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise FormatError(path, None if mark is None else mark.line + 1, f"is not valid YAML ({getattr(exc, 'problem', exc)})") from None
    try:
        fu, fv, cu, cv = (float(v) for v in doc["intrinsics"])
        w, h = (int(v) for v in doc["resolution"])
        T_BS = np.array(doc["T_BS"]["data"], dtype=np.float64).reshape(4, 4)
        model = doc.get("distortion_model", "radial-tangential")
        coeffs = np.array(doc.get("distortion_coefficients", [0, 0, 0, 0]), dtype=np.float64)
    except (KeyError, TypeError, ValueError) as exc:
        raise FormatError(path, None, f"lacks or mangles a camera field ({exc}); expected intrinsics, resolution, T_BS.data") from None
    if doc.get("camera_model", "pinhole") != "pinhole" or model != "radial-tangential":
        raise FormatError(path, None, f"camera model {doc.get('camera_model')}/{model}: only pinhole with radial-tangential distortion is read")
    return Camera(intrinsics(fu, fv, cu, cv), (h, w), coeffs if np.any(coeffs) else None), T_BS


def read_euroc(folder, camera: str = "cam0", max_gap: float = 0.02, need_poses: bool = True) -> Recording:
    root = mav0(Path(folder))
    cam_dir = root / camera
    stamps, names = read_stamped_files(cam_dir / "data.csv")
    cam, T_BS = read_sensor_yaml(cam_dir / "sensor.yaml")
    rec = Recording(ImageFiles(tuple(cam_dir / "data" / n for n in names)), stamps, cam, source=f"{root} (EuRoC, {camera})")
    gt_path = root / "state_groundtruth_estimate0" / "data.csv"
    if not gt_path.is_file():
        if need_poses:
            raise FormatError(gt_path, None, "no ground truth (pass need_poses=False to read the images alone)")
        return rec
    body = read_euroc_csv(gt_path)
    return with_poses_at_frames(rec, body.stamps, body.poses, max_gap, str(gt_path), T_BS)
