"""The one way frames reach a model: a recording's images decoded by ``recording.read_image``,
undistorted and cropped as the recording says (``convert.FramePipeline``), then made what the
models see (``model_input``: three RGB channels, or grey in all three, area-resampled to the
model's input size). Training's frame cache, ``clvo infer``, ``eval``, ``adapt``, ``flow-eval`` and
the test predictions of ``clvo reproduce`` all read through here, so a model meets at inference
the tensors it was trained on; :class:`FrameSpec` is how a checkpoint's config says which."""

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FrameSpec:
    """How a model's frames are made: its input size and whether colour is dropped (``data.grey``:
    grey in all three channels, as KITTI's ``image_0`` cameras record). Every run saves it in its
    config (``model.height``, ``model.width``, ``data.grey``) and so in its checkpoints."""

    height: int
    width: int
    grey: bool = False

    @classmethod
    def of(cls, cfg: dict) -> "FrameSpec":
        """From a training config as a checkpoint holds it; one written before ``data.grey`` existed
        trained on colour."""
        return cls(int(cfg["model"]["height"]), int(cfg["model"]["width"]), bool(cfg.get("data", {}).get("grey", False)))


def rgb(img: np.ndarray, grey: bool = False) -> np.ndarray:
    """A decoded BGR or grey image as three RGB channels (grey repeated); ``grey`` turns a colour
    image grey first (OpenCV's BT.601 weights)."""
    import cv2

    if grey and img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    return cv2.cvtColor(img, cv2.COLOR_GRAY2RGB) if img.ndim == 2 else img[..., ::-1]


def model_input(img: np.ndarray, height: int, width: int, grey: bool = False) -> np.ndarray:
    """A decoded BGR (or grey) image as the models see it: (H, W, 3) uint8 RGB, area-resampled."""
    import cv2

    if img.shape[:2] != (height, width):
        img = cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)
    return rgb(img, grey)


def load_frame(path, height: int, width: int, grey: bool = False) -> np.ndarray:
    """One image file as the models see it."""
    from .recording import read_image

    return model_input(read_image(path), height, width, grey)


def model_frames(rec, spec: FrameSpec) -> Iterator[tuple[float, np.ndarray]]:
    """(time stamp, (H, W, 3) uint8 RGB) of each frame of the Recording ``rec``, one at a time."""
    from .convert import FramePipeline

    pipe = FramePipeline(rec.camera, rec.crop)
    for stamp, (name, img) in zip(rec.stamps, rec.frames.frames()):
        yield float(stamp), model_input(pipe(name, img), spec.height, spec.width, spec.grey)
