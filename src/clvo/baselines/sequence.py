"""A classical baseline on one recording (a KITTI-layout sequence, or anything a reader returns):
frames, calibration and stereo baseline from it, one call for ``clvo baseline`` and ``clvo
reproduce`` alike."""

import csv
from pathlib import Path

import numpy as np

from .mono import MonoConfig, MonoVO
from .stereo import StereoVO


def baseline_camera(root: str | Path, name: str, camera: str = "auto") -> str:
    """``auto``: the grey left camera ``image_0`` where there is one (KITTI's ground truth is that
    camera's), else the colour ``image_2`` (rendered data)."""
    if camera != "auto":
        return camera
    return "image_0" if (Path(root) / "sequences" / name / "image_0").is_dir() else "image_2"


def run_baseline(method: str, root: str | Path, name: str, camera_height: float | None = 1.65, scale: str = "height",
                 progress: bool = False, camera: str = "auto", config: MonoConfig | None = None) -> tuple[np.ndarray, list[dict]]:
    """(N, 4, 4) camera-to-world poses and the per-frame log of ``mono`` (VISO2-M-like, metric
    scale from the camera height; ``scale="gt"`` takes it from the ground truth, for diagnosis)
    or ``stereo`` (VISO2-S-like) on sequence ``name`` of the KITTI-layout ``root``. ``camera_height=None``:
    a handheld camera, mono poses up to scale (:func:`mono_config`); ``config`` replaces that config."""
    from ..recordings.readers import read_kitti

    rec = read_kitti(root, name, baseline_camera(root, name, camera), need_poses=scale == "gt" and method == "mono")
    return run_on_recording(method, rec, camera_height, scale, progress, config)


def run_on_recording(method: str, rec, camera_height: float | None = 1.65, scale: str = "height", progress: bool = False,
                     config: MonoConfig | None = None) -> tuple[np.ndarray, list[dict]]:
    """The same on any :class:`clvo.recordings.recording.Recording` (undistorted and cropped as it says)."""
    from ..io import FormatError
    from ..recordings.convert import FramePipeline

    if camera_height is not None and camera_height <= 0:
        raise ValueError(f"--camera-height is the camera's height above the road in metres, a positive number; got {camera_height}")
    left = FramePipeline(rec.camera, rec.crop)
    K = left.camera.K
    n = len(rec)
    if method == "mono":
        if scale == "gt" and rec.poses is None:
            raise FormatError(rec.source, None, "has no ground truth to take the scale from (--scale gt)")
        return MonoVO(K, config or mono_config(camera_height, scale)).run(GreyFrames(left, rec.frames), rec.poses, progress=progress, total=n)
    if method != "stereo":
        raise ValueError(f"baseline must be mono or stereo, got {method!r}")
    if rec.right is None or rec.baseline is None:
        left_cam = Path(rec.frames.paths[0]).parent.name if hasattr(rec.frames, "paths") else ""
        right = {"image_0": "image_1/", "image_2": "image_3/"}.get(left_cam, "a rectified right camera")
        raise FormatError(rec.source, None, f"stereo needs {right} beside its {left_cam or 'left camera'} with as many images, and the right "
                          "camera's projection in calib.txt (render with clvo synth --stereo)")
    return StereoVO(K, rec.baseline).run(zip(left.grey(rec.frames), left.grey(rec.right)), progress=progress, total=n)


class GreyFrames:
    """A recording's frames through a pipeline as grey images, read anew by every iteration (mono VO's second
    pass reads them again instead of holding a sequence's frames in memory)."""

    def __init__(self, pipeline, frames):
        self.pipeline, self.frames = pipeline, frames

    def __iter__(self):
        return iter(self.pipeline.grey(self.frames))


def mono_config(camera_height: float | None, scale: str = "height") -> MonoConfig:
    """VISO2-M-like for a car's camera ``camera_height`` metres above the road, or, with ``None``, for a
    handheld one: no ground, each motion's length carried on from the last (up to scale), and none of a
    car's priors (forward motion, no reversing)."""
    if camera_height is None:
        return MonoConfig(ground="none", scale_mode=scale, prior_turn_deg=0.0, flip_backward=False)
    return MonoConfig(camera_height=camera_height, scale_mode=scale)


def write_log(path: str | Path, log: list[dict]) -> Path:
    """The per-frame log as CSV (state, tracks, inliers, scale...)."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(log[0]))
        w.writeheader()
        w.writerows(log)
    return path


def flagged_frames(log: list[dict]) -> int:
    return sum(1 for r in log if not str(r["state"]).startswith(("ok", "init")))
