"""The one way frames reach a model: a recording's images decoded by ``recording.read_image``,
undistorted and cropped as the recording says (``convert.FramePipeline``), then made what the
models see (``model_input``: the whole image, or its centred window of the model's aspect, area-
resampled to the model's input size, as three RGB channels or grey in all three). Training's frame cache, ``clvo infer``, ``eval``, ``adapt``, ``flow-eval`` and
the test predictions of ``clvo reproduce`` all read through here, so a model meets at inference
the tensors it was trained on; :class:`FrameSpec` is how a checkpoint's config says which."""

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

FITS = ("resize", "crop")


@dataclass(frozen=True)
class FrameSpec:
    """How a model's frames are made: its input size, how an image of another shape is fitted to it
    (``data.fit``: ``resize`` the whole image, stretching it where the aspects differ, or ``crop``
    its centred window of the input's aspect and resize that, so that pixels stay square across
    KITTI's 1241x376, 1242x375 and 1226x370) and whether colour is dropped (``data.grey``: grey in
    all three channels, as KITTI's ``image_0`` cameras record). Every run saves it in its config
    (``model.height``, ``model.width``, ``data.fit``, ``data.grey``) and so in its checkpoints."""

    height: int
    width: int
    grey: bool = False
    fit: str = "resize"

    def __post_init__(self):
        if self.fit not in FITS:
            raise ValueError(f"data.fit must be one of {', '.join(FITS)}, got {self.fit!r}")

    @classmethod
    def of(cls, cfg: dict) -> "FrameSpec":
        """From a training config as a checkpoint holds it; one written before ``data.grey`` or
        ``data.fit`` existed trained on colour, resized."""
        data = cfg.get("data", {})
        return cls(int(cfg["model"]["height"]), int(cfg["model"]["width"]), bool(data.get("grey", False)), str(data.get("fit", "resize")))

    def window(self, size: tuple[int, int]) -> tuple[int, int, tuple[int, int]]:
        """(top, left, (h, w)) of the part of a ``size`` (H, W) image that becomes the input: all of
        it for ``resize``; for ``crop`` the largest centred window whose aspect is the input's."""
        h, w = size
        if self.fit == "resize":
            return 0, 0, (h, w)
        if w * self.height > h * self.width:
            cw = min(w, round(h * self.width / self.height))
            return 0, (w - cw) // 2, (h, cw)
        ch = min(h, round(w * self.height / self.width))
        return (h - ch) // 2, 0, (ch, w)

    def camera(self, cam):
        """The ``recording.Camera`` of the input made from images of ``cam``: the intrinsics follow
        the window and the resize."""
        top, left, size = self.window(cam.size)
        return cam.cropped(top, left, size).resized((self.height, self.width))

    def fitted(self, img: np.ndarray) -> np.ndarray:
        """``img`` cut to :meth:`window` (a view; the whole image for ``resize``)."""
        top, left, (h, w) = self.window(img.shape[:2])
        return img[top : top + h, left : left + w]


def rgb(img: np.ndarray, grey: bool = False) -> np.ndarray:
    """A decoded BGR or grey image as three RGB channels (grey repeated); ``grey`` turns a colour
    image grey first (OpenCV's BT.601 weights)."""
    import cv2

    if grey and img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    return cv2.cvtColor(img, cv2.COLOR_GRAY2RGB) if img.ndim == 2 else img[..., ::-1]


def model_input(img: np.ndarray, spec: FrameSpec) -> np.ndarray:
    """A decoded BGR (or grey) image as the models see it: (H, W, 3) uint8 RGB, fitted as ``spec``
    says and area-resampled."""
    import cv2

    img = np.ascontiguousarray(spec.fitted(img))
    if img.shape[:2] != (spec.height, spec.width):
        img = cv2.resize(img, (spec.width, spec.height), interpolation=cv2.INTER_AREA)
    return rgb(img, spec.grey)


def load_frame(path, spec: FrameSpec) -> np.ndarray:
    """One image file as the models see it."""
    from .recording import read_image

    return model_input(read_image(path), spec)


def model_frames(rec, spec: FrameSpec) -> Iterator[tuple[float, np.ndarray]]:
    """(time stamp, (H, W, 3) uint8 RGB) of each frame of the Recording ``rec``, one at a time."""
    from .convert import FramePipeline

    pipe = FramePipeline(rec.camera, rec.crop)
    for stamp, (name, img) in zip(rec.stamps, rec.frames.frames()):
        yield float(stamp), model_input(pipe(name, img), spec)
