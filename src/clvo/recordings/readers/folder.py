"""A plain folder of images, or a video file (OpenCV), with intrinsics given or guessed from a
field of view, and time stamps from a file, from the file names, or from a frame rate."""

import os
from pathlib import Path

import numpy as np

from ...io import FormatError, read_kitti_times
from ..recording import Camera, ImageFiles, Recording, VideoFrames, image_files, read_image


def camera_for(size: tuple[int, int], K: np.ndarray | None, fov: float | None, distortion=None, where="") -> Camera:
    if K is None and fov is None:
        raise ValueError(f"{where}: give the intrinsics (--intrinsics FX FY CX CY) or the horizontal field of view (--fov DEG)")
    cam = Camera(np.asarray(K, dtype=np.float64), size) if K is not None else Camera.from_fov(size, fov)
    if distortion is not None:
        cam = Camera(cam.K, size, np.asarray(distortion, dtype=np.float64))
    return cam


def stamps_from_names(paths: list[Path]) -> np.ndarray | None:
    """File stems that are time stamps: seconds, or nanoseconds where they are whole numbers over
    1e12. Frame counters (``000000.png``, ``000001.png``, ... as ffmpeg and KITTI name frames) are not."""
    try:
        v = np.array([float(p.stem) for p in paths])
    except ValueError:
        return None
    if np.all(v == np.round(v)) and v.max() < 1e7:
        return None
    if np.all(v == np.round(v)) and v.min() > 1e12:
        v = np.array([int(p.stem) for p in paths], dtype=np.int64) * 1e-9
    return v


def read_image_folder(folder, K=None, fov: float | None = None, distortion=None, times=None, fps: float | None = None) -> Recording:
    """Images sorted by name. Stamps: ``times`` (one a line), else ``fps``, else file names that are time stamps."""
    folder = Path(folder)
    paths = image_files(folder)
    if times is not None:
        stamps = read_kitti_times(times)
        if len(stamps) != len(paths):
            raise FormatError(times, None, f"holds {len(stamps)} time stamps but {folder} holds {len(paths)} images")
    elif fps is not None:
        stamps = np.arange(len(paths)) / check_fps(fps)
    elif (named := stamps_from_names(paths)) is not None:
        stamps = named
        paths = [paths[i] for i in np.argsort(stamps, kind="stable")]
        stamps = np.sort(stamps)
        dup = np.flatnonzero(np.diff(stamps) == 0)
        if dup.size:
            raise FormatError(paths[dup[0] + 1], None, "has the same time stamp as another image")
    else:
        raise ValueError(f"{folder}: image names are not time stamps; give a times file (--times) or a frame rate (--fps)")
    size = read_image(paths[0]).shape[:2]
    return Recording(ImageFiles(tuple(paths)), stamps, camera_for(size, K, fov, distortion, str(folder)), source=f"{folder} (images)")


def check_fps(fps: float) -> float:
    if not fps > 0:
        raise ValueError(f"frame rate must be positive, got {fps}")
    return float(fps)


def read_video(path, K=None, fov: float | None = None, distortion=None, fps: float | None = None) -> Recording:
    """Every frame of a video; stamps from ``fps`` or the container's frame rate."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise FormatError(path, None, "no such video file")
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # FFmpeg's own complaints about a broken file; the error below says it
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise FormatError(path, None, "cannot be opened as a video (unknown container or codec?)")
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        rate = fps or cap.get(cv2.CAP_PROP_FPS)
        ok, first = cap.read()
        if not ok:
            raise FormatError(path, None, "holds no decodable frame")
        if n <= 0:
            n = 1 + sum(1 for _ in iter(lambda: cap.read()[0] or None, None))
    finally:
        cap.release()
    if not rate or rate <= 0:
        raise ValueError(f"{path}: the video gives no frame rate; pass --fps")
    stamps = np.arange(n) / check_fps(rate)
    return Recording(VideoFrames(path, tuple(range(n))), stamps, camera_for(first.shape[:2], K, fov, distortion, str(path)),
                     source=f"{path} (video)")
