"""Any :class:`Recording` written as a KITTI-layout sequence that every ``clvo`` command reads:
``sequences/NN/image_0`` (grey) or ``image_2`` (colour), ``image_1``/``image_3`` for a right camera,
``calib.txt`` (P0..P3), ``times.txt`` (seconds from the first frame), ``poses/NN.txt`` (camera-to-world
from the first frame, as KITTI's), ``gps/NN.txt`` (``t east north up``) and ``convert.json``."""

import json
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ..io import FormatError, write_kitti_poses, write_kitti_times
from .recording import Camera, Recording


def parse_size(text: str, round_to: int = 0, option: str = "size") -> tuple[int, int]:
    """``HEIGHTxWIDTH`` as two ints, at least 8x8, rounded to multiples of ``round_to`` where it is given;
    messages name ``option``."""
    try:
        h, w = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"{option} must be HEIGHTxWIDTH, e.g. 192x640, got {text!r}") from None
    if round_to:
        h, w = max(round_to, round(h / round_to) * round_to), max(round_to, round(w / round_to) * round_to)
    if h < 8 or w < 8:
        raise ValueError(f"{option} must be at least 8x8, got {text!r}")
    return h, w


class FramePipeline:
    """Undistort (where the camera has distortion), crop, then resample to ``size``; the camera of the
    result is ``camera``."""

    def __init__(self, camera: Camera, crop=None, size: tuple[int, int] | None = None):
        import cv2

        self.source = camera
        self.maps = None
        cam = Camera(camera.K, camera.size)
        if camera.distortion is not None:
            h, w = camera.size
            self.maps = cv2.initUndistortRectifyMap(camera.K, camera.distortion, None, camera.K, (w, h), cv2.CV_32FC1)
        self.crop = crop
        if crop is not None:
            top, left, (ch, cw) = crop
            if top < 0 or left < 0 or top + ch > cam.size[0] or left + cw > cam.size[1]:
                raise ValueError(f"crop {cw}x{ch} at ({left}, {top}) does not fit in {cam.size[1]}x{cam.size[0]} images")
            cam = cam.cropped(top, left, (ch, cw))
        self.size = size
        self.camera = cam.resized(size) if size is not None else cam

    @property
    def identity(self) -> bool:
        return self.maps is None and self.crop is None and self.size is None

    def grey(self, frames) -> Iterator[np.ndarray]:
        """The frames through the pipeline as uint8 grey images (files decoded straight to grey
        where nothing is to be done to them, as a KITTI ``image_0`` reader would)."""
        import cv2

        from .recording import ImageFiles

        if self.identity and isinstance(frames, ImageFiles):
            for p in frames.paths:
                img = cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)
                if img is None:
                    raise FormatError(p, None, "cannot be decoded as an image")
                yield img
            return
        for name, img in frames.frames():
            img = self(name, img)
            yield img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)

    def __call__(self, name: str, img: np.ndarray) -> np.ndarray:
        import cv2

        if img.shape[:2] != self.source.size:
            raise FormatError(name.split("#")[0], None, f"is {img.shape[1]}x{img.shape[0]}, but the sequence's images are "
                              f"{self.source.size[1]}x{self.source.size[0]} (images of one sequence must share a size)")
        if self.maps is not None:
            img = cv2.remap(img, *self.maps, cv2.INTER_LINEAR)
        if self.crop is not None:
            top, left, (ch, cw) = self.crop
            img = img[top:top + ch, left:left + cw]
        if self.size is not None and img.shape[:2] != self.size:
            h, w = self.size
            shrink = h < img.shape[0] and w < img.shape[1]
            img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)
        return img


def projection(K: np.ndarray, tx: float = 0.0) -> np.ndarray:
    """KITTI's P = K [I | (tx, 0, 0)]: ``tx`` = -baseline (metres) for the right camera."""
    return K @ np.hstack([np.eye(3), np.array([[tx], [0.0], [0.0]])])


def write_kitti_sequence(rec: Recording, root, sequence: str, size: tuple[int, int] | None = None, progress: bool = True,
                         overwrite: bool = False) -> dict:
    """Write ``rec`` as ``root/sequences/<sequence>``; returns what ``convert.json`` records."""
    root = Path(root)
    if root.exists() and not root.is_dir():
        raise FormatError(root, None, "is a file; --out must be a folder (the KITTI root to write)")
    seq_dir = root / "sequences" / sequence
    if seq_dir.exists() and any(seq_dir.iterdir()) and not overwrite:
        raise FileExistsError(f"{seq_dir} already holds a sequence; choose another --sequence or pass --overwrite")
    if len(rec) < 2:
        raise ValueError(f"{rec.source}: {len(rec)} frame(s) left to write; a sequence needs at least two")
    left = FramePipeline(rec.camera, rec.crop, size)
    first = next(iter(rec.frames.select([0]).frames()))
    left(*first)  # a first frame of the wrong size fails here, before anything is written
    grey = rec.frames.stored_grey()
    tmp = seq_dir.with_name(f".{sequence}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    made = [p for p in (root, root / "sequences", root / "poses", root / "gps") if not p.exists()]
    refs = {"poses": root / "poses" / f"{sequence}.txt", "gps": root / "gps" / f"{sequence}.txt"}
    partial = {k: p.with_name(p.name + ".partial") for k, p in refs.items()}
    try:
        tmp.mkdir(parents=True)
        info = _write(rec, tmp, sequence, left, grey, progress)
        if rec.poses is not None:
            write_kitti_poses(partial["poses"], np.linalg.inv(rec.poses[0]) @ rec.poses)
        if rec.gps is not None:
            gps = rec.gps.copy()
            gps[:, 0] -= info["time_origin"]
            partial["gps"].parent.mkdir(exist_ok=True)
            np.savetxt(partial["gps"], gps, fmt="%.9f", header="t east north up (seconds from the first frame, metres)")
        if seq_dir.exists():
            shutil.rmtree(seq_dir)
        tmp.rename(seq_dir)
        for k, p in refs.items():  # an overwritten sequence keeps no ground truth or GPS of the recording it replaces
            if partial[k].exists():
                partial[k].replace(p)
            else:
                p.unlink(missing_ok=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for p in partial.values():
            p.unlink(missing_ok=True)
        for p in reversed(made):  # folders this call created, left empty by the failure
            if p.is_dir() and not any(p.iterdir()):
                p.rmdir()
        raise
    return info


def _write(rec: Recording, seq_dir: Path, sequence: str, left: FramePipeline, grey: bool, progress: bool) -> dict:
    import cv2
    from tqdm import tqdm

    cams = ("image_0", "image_1") if grey else ("image_2", "image_3")
    K = left.camera.K
    stereo = rec.right is not None and rec.baseline is not None
    P_left, P_right = projection(K), projection(K, -rec.baseline) if stereo else projection(K)
    (seq_dir / "calib.txt").write_text("".join(f"{k}: " + " ".join(f"{v:.12e}" for v in P.ravel()) + "\n"
                                               for k, P in (("P0", P_left), ("P1", P_right), ("P2", P_left), ("P3", P_right))))
    streams = [(cams[0], rec.frames)] + ([(cams[1], rec.right)] if stereo else [])
    for cam, frames in streams:
        out = seq_dir / cam
        out.mkdir(exist_ok=True)
        for i, (name, img) in enumerate(tqdm(frames.frames(), total=len(frames), desc=f"{sequence}/{cam}", disable=not progress, unit="frame")):
            img = left(name, img)
            if grey and img.ndim == 3:
                img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
            elif not grey and img.ndim == 2:
                img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
            if not cv2.imwrite(str(out / f"{i:06d}.png"), img):
                raise OSError(f"{out / f'{i:06d}.png'}: could not be written")
    origin = float(rec.stamps[0])
    if rec.jump_note():
        rec.notes.append(rec.jump_note())
    write_kitti_times(seq_dir / "times.txt", rec.stamps - origin, fmt="%.9e")
    info = {
        "source": rec.source, "frames": len(rec), "dropped": rec.dropped, "time_jumps": rec.jumps, "notes": rec.notes, "camera": cams[0], "stereo": stereo,
        "size": list(left.camera.size), "K": K.tolist(), "undistorted": rec.camera.distortion is not None,
        "crop": None if rec.crop is None else [rec.crop[0], rec.crop[1], list(rec.crop[2])],
        "time_origin": origin, "poses": rec.poses is not None, "gps": rec.gps is not None,
        "first_pose": None if rec.poses is None else rec.poses[0].tolist(),
    }
    (seq_dir / "convert.json").write_text(json.dumps(info, indent=2) + "\n")
    return info
