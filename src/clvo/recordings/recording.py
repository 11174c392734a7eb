"""One camera's recording as every reader returns it: frames, time stamps, intrinsics and, where
there is ground truth, camera-to-world poses in KITTI's camera frame (x right, y down, z forward).

``clvo convert`` writes any recording as a KITTI-layout sequence, which every other command reads.
"""

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..io import FormatError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")


def image_files(folder: Path) -> list[Path]:
    """The images of a folder in name order; an error that names the folder where there are none."""
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES) if folder.is_dir() else []
    if not files:
        raise FormatError(folder, None, "holds no .png or .jpg images")
    return files


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics of images of ``size`` (H, W); ``distortion`` in OpenCV's order
    (k1, k2, p1, p2[, k3]) where the images are not yet undistorted."""

    K: np.ndarray
    size: tuple[int, int]
    distortion: np.ndarray | None = None

    @classmethod
    def from_fov(cls, size: tuple[int, int], hfov_deg: float) -> "Camera":
        """Square pixels, principal point at the centre, focal length from the horizontal field of view."""
        if not 0 < hfov_deg < 180:
            raise ValueError(f"field of view must lie between 0 and 180 degrees, got {hfov_deg}")
        h, w = size
        f = 0.5 * w / np.tan(np.radians(hfov_deg) / 2)
        return cls(intrinsics(f, f, (w - 1) / 2, (h - 1) / 2), size)

    def cropped(self, top: int, left: int, size: tuple[int, int]) -> "Camera":
        K = self.K.copy()
        K[0, 2] -= left
        K[1, 2] -= top
        return replace(self, K=K, size=size)

    def resized(self, size: tuple[int, int]) -> "Camera":
        """Intrinsics of the image resampled to ``size``, pixel centres mapped onto pixel centres."""
        sy, sx = size[0] / self.size[0], size[1] / self.size[1]
        K = self.K.copy()
        K[0, 0] *= sx
        K[1, 1] *= sy
        K[0, 2] = (K[0, 2] + 0.5) * sx - 0.5
        K[1, 2] = (K[1, 2] + 0.5) * sy - 0.5
        return replace(self, K=K, size=size)


def degrees_across(width_px: float, focal_px: float) -> float:
    """The horizontal field of view, in degrees, of an image ``width_px`` wide at focal length
    ``focal_px`` (the inverse of :meth:`Camera.from_fov`'s focal length)."""
    return float(np.degrees(2 * np.arctan(width_px / (2 * focal_px))))


def intrinsics(fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def read_image(path: Path) -> np.ndarray:
    """uint8 grey (H, W) or BGR (H, W, 3); a file that does not decode is a FormatError naming it."""
    import cv2

    if not Path(path).is_file():
        raise FormatError(path, None, "no such image file")
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise FormatError(path, None, "cannot be decoded as an image (empty, truncated or not an image)")
    if img.dtype != np.uint8:
        img = (img / 257).astype(np.uint8) if img.dtype == np.uint16 else img.astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[:, :, :3]
    if img.ndim == 3 and (img[:, :, 0] == img[:, :, 1]).all() and (img[:, :, 1] == img[:, :, 2]).all():
        img = img[:, :, 0]
    return img


@dataclass(frozen=True)
class ImageFiles:
    """Frames stored one image file each."""

    paths: tuple[Path, ...]

    def __len__(self) -> int:
        return len(self.paths)

    def select(self, index: np.ndarray) -> "ImageFiles":
        return ImageFiles(tuple(self.paths[i] for i in np.asarray(index, dtype=np.int64)))

    def frames(self) -> Iterator[tuple[str, np.ndarray]]:
        for p in self.paths:
            yield str(p), read_image(p)

    def stored_grey(self) -> bool:
        """Whether the files hold one channel (a colour file of grey content is still colour)."""
        import cv2

        img = cv2.imread(str(self.paths[0]), cv2.IMREAD_UNCHANGED)
        return img is not None and img.ndim == 2


@dataclass(frozen=True)
class VideoFrames:
    """Frames ``indices`` (increasing) of a video file, decoded in order (seeking is inexact in many codecs)."""

    path: Path
    indices: tuple[int, ...]

    def __len__(self) -> int:
        return len(self.indices)

    def select(self, index: np.ndarray) -> "VideoFrames":
        return VideoFrames(self.path, tuple(self.indices[i] for i in np.asarray(index, dtype=np.int64)))

    def stored_grey(self) -> bool:
        return False

    def frames(self) -> Iterator[tuple[str, np.ndarray]]:
        import cv2

        cap = cv2.VideoCapture(str(self.path))
        if not cap.isOpened():
            raise FormatError(self.path, None, "cannot be opened as a video")
        wanted, k, i = self.indices, 0, 0
        try:
            while k < len(wanted):
                ok, img = cap.read()
                if not ok:
                    raise FormatError(self.path, None, f"ends at frame {i}, before frame {wanted[k]}")
                if i == wanted[k]:
                    yield f"{self.path}#{i}", img
                    k += 1
                i += 1
        finally:
            cap.release()


FrameSource = ImageFiles | VideoFrames


@dataclass
class Recording:
    """``frames[i]`` was taken at ``stamps[i]`` (seconds); ``poses[i]`` is its camera-to-world pose.

    ``right`` and ``baseline`` (metres) describe a rectified right camera where there is one;
    ``gps`` holds (M, 4) rows ``t x y z`` of a GPS track in local metric coordinates (east, north,
    up), for data without ground truth; ``crop`` (top, left, (H, W)) is cut from every frame before
    any resize (the paper crops Malaga to KITTI's aspect); ``dropped`` counts frames a reader left out because the
    ground truth does not cover their time, and ``jumps`` says where such frames lay between two that were kept.
    """

    frames: FrameSource
    stamps: np.ndarray
    camera: Camera
    poses: np.ndarray | None = None
    right: FrameSource | None = None
    baseline: float | None = None
    gps: np.ndarray | None = None
    crop: tuple[int, int, tuple[int, int]] | None = None
    source: str = ""
    dropped: int = 0
    notes: list[str] = field(default_factory=list)
    jumps: list[dict] = field(default_factory=list)  # time_jumps: frames dropped between two kept, consecutively numbered ones

    def __post_init__(self):
        self.stamps = np.asarray(self.stamps, dtype=np.float64)
        n = len(self.frames)
        if len(self.stamps) != n:
            raise ValueError(f"{self.source}: {len(self.stamps)} time stamps for {n} frames")
        if self.poses is not None and len(self.poses) != n:
            raise ValueError(f"{self.source}: {len(self.poses)} poses for {n} frames")
        if self.right is not None and len(self.right) != n:
            raise ValueError(f"{self.source}: {len(self.right)} right frames for {n} left frames")

    def __len__(self) -> int:
        return len(self.frames)

    def select(self, index) -> "Recording":
        index = np.arange(len(self))[index]
        return replace(
            self,
            frames=self.frames.select(index),
            stamps=self.stamps[index],
            poses=None if self.poses is None else self.poses[index],
            right=None if self.right is None else self.right.select(index),
            notes=list(self.notes),
            jumps=_selected_jumps(self.jumps, index, self.stamps),
        )

    def jump_note(self) -> str | None:
        """A warning where frames dropped inside ground-truth gaps lie between two kept frames."""
        if not self.jumps:
            return None
        shown = ", ".join(f"{j['after']}-{j['after'] + 1} ({j['seconds']:.3f} s, {j['dropped']} dropped)" for j in self.jumps[:5])
        steady = np.delete(np.diff(self.stamps), [j["after"] for j in self.jumps])
        usual = float(np.median(steady if len(steady) else np.diff(self.stamps)))
        return (f"warning: frames dropped inside ground-truth gaps leave {len(self.jumps)} jump(s) between consecutively numbered frames: "
                f"{shown}{' ...' if len(self.jumps) > 5 else ''} where frames are otherwise {usual:.3f} s apart; "
                "times.txt keeps the true times, and a model fed consecutive frames sees the jump (convert.json's time_jumps lists them all)")

    def every(self, k: int) -> "Recording":
        """Every ``k``-th frame, as the paper subsamples its 30 Hz human-motion data (k = 6)."""
        if k < 1:
            raise ValueError(f"every must be a positive whole number, got {k}")
        return self.select(slice(None, None, k))


def with_poses_at_frames(rec: Recording, gt_stamps: np.ndarray, gt_poses: np.ndarray, max_gap: float, what: str,
                         body_to_camera: np.ndarray | None = None) -> Recording:
    """``rec`` with ground truth interpolated to its frame times (linear in translation, slerp in
    rotation) and then, where the ground truth tracks a body, moved to the camera: T_WC = T_WB T_BC
    (interpolating camera poses instead would bend the lever arm). Frames the ground truth does not
    cover within ``max_gap`` seconds are dropped and counted."""
    from .interpolate import interpolate_poses

    poses, keep = interpolate_poses(gt_stamps, gt_poses, rec.stamps, max_gap)
    if not keep.any():
        raise FormatError(what, None, f"covers none of the {len(rec)} frame times ({rec.stamps[0]:.3f}..{rec.stamps[-1]:.3f} s)"
                          f" between samples at most {max_gap} s apart (ground truth spans {gt_stamps[0]:.3f}..{gt_stamps[-1]:.3f} s, median step "
                          f"{np.median(np.diff(gt_stamps)) if len(gt_stamps) > 1 else 0:.3g} s); one clock? raise --max-gap for sparser ground truth")
    kept = np.flatnonzero(keep)
    out = rec.select(kept)
    out.poses = poses[keep] if body_to_camera is None else poses[keep] @ body_to_camera
    out.dropped = rec.dropped + int((~keep).sum())
    if out.dropped:
        out.notes.append(f"dropped {out.dropped} of {len(rec)} frames outside the ground truth's time span or its gaps over {max_gap} s")
    out.jumps = _merged_jumps(out.jumps, time_jumps(kept, out.stamps))  # out.jumps: rec's own, remapped by select
    return out


def _selected_jumps(jumps: list[dict], index: np.ndarray, stamps: np.ndarray) -> list[dict]:
    """``jumps`` of a recording after keeping frames ``index`` (increasing) of it: each falls between
    the two kept frames around it (jumps between the same two merge)."""
    moved = []
    for j in jumps:
        pos = int(np.searchsorted(index, j["after"], side="right")) - 1
        if 0 <= pos < len(index) - 1:
            moved.append({"after": pos, "seconds": float(stamps[index[pos + 1]] - stamps[index[pos]]), "dropped": j["dropped"]})
    return _merged_jumps(moved, [])


def _merged_jumps(a: list[dict], b: list[dict]) -> list[dict]:
    """Two lists of jumps over the same frames as one: a jump between the same two frames counts the
    frames dropped by both."""
    merged: dict[int, dict] = {}
    for j in a + b:
        if j["after"] in merged:
            merged[j["after"]] = {**merged[j["after"]], "dropped": merged[j["after"]]["dropped"] + j["dropped"]}
        else:
            merged[j["after"]] = dict(j)
    return [merged[k] for k in sorted(merged)]


def time_jumps(kept: np.ndarray, stamps: np.ndarray) -> list[dict]:
    """Where frames were dropped between two kept ones: ``after`` is the written index before the
    jump, ``seconds`` the time between the two, ``dropped`` how many frames lay between them."""
    between = np.diff(kept) - 1
    return [{"after": int(i), "seconds": float(stamps[i + 1] - stamps[i]), "dropped": int(between[i])} for i in np.flatnonzero(between)]
