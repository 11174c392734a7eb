"""The one way frames reach a model: a recording's images decoded by ``recording.read_image``,
undistorted and cropped as the recording says (``convert.FramePipeline``), then made what the
models see (``model_input``: the whole image, or its centred window of the model's aspect, a
wider camera's centre where the model knows the fields of view it trained on, area-resampled to
the model's input size, as three RGB channels or grey in all three, under one gain where the model
names the exposure it trained on). Training's frame cache,
``clvo infer``, ``eval``, ``adapt``, ``flow-eval`` and the test predictions of ``clvo reproduce``
all read through here, so a model meets at inference the tensors it was trained on;
:class:`FrameSpec` is how a checkpoint's config says which."""

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

FITS = ("resize", "crop")
FOV_TARGETS = ("bound", "middle")
FOV_PADS = ("reflect", "constant", "none")


@dataclass(frozen=True)
class FrameSpec:
    """How a model's frames are made: its input size, how an image of another shape is fitted to it
    (``data.fit``: ``resize`` the whole image, stretching it where the aspects differ, or ``crop``
    its centred window of the input's aspect and resize that, so that pixels stay square across
    KITTI's 1241x376, 1242x375 and 1226x370), whether colour is dropped (``data.grey``: grey in all
    three channels, as KITTI's ``image_0`` cameras record) and the fields of view the model knows
    (``data.fov``: the range, in degrees across at its input, that its training cameras spanned; a
    camera outside it is brought to the range's middle, ``data.fov_to=middle``, or its nearest end,
    ``bound``, by cutting out the centre of a wider camera's window or by shrinking a narrower one's
    inside a border, ``data.fov_pad``: ``none`` leaves a narrower camera as it is, ``reflect`` or
    ``constant`` (black) borders it; ``data.fov`` None: every camera as it is. The defaults are what
    the shipped model's validation chose, weights/clvo_tiny_synth.md) and the exposure
    (``data.exposure``: the mean grey level, 0-1, that one gain a frame brings each frame to, as a
    camera's exposure control would; None: as it comes). Every run saves it in its config
    (``model.height``, ``model.width``, ``data.*``) and so in its checkpoints."""

    height: int
    width: int
    grey: bool = False
    fit: str = "resize"
    fov: tuple[float, float] | None = None
    fov_to: str = "middle"
    fov_pad: str = "none"
    exposure: float | None = None

    def __post_init__(self):
        if self.fit not in FITS:
            raise ValueError(f"data.fit must be one of {', '.join(FITS)}, got {self.fit!r}")
        if self.fov is not None and not (len(self.fov) == 2 and 0 < self.fov[0] <= self.fov[1] < 180):
            raise ValueError(f"data.fov is [narrowest, widest] degrees across, within (0, 180), got {self.fov!r}")
        if self.fov_to not in FOV_TARGETS:
            raise ValueError(f"data.fov_to must be one of {', '.join(FOV_TARGETS)}, got {self.fov_to!r}")
        if self.fov_pad not in FOV_PADS:
            raise ValueError(f"data.fov_pad must be one of {', '.join(FOV_PADS)}, got {self.fov_pad!r}")
        if self.exposure is not None and not 0 < self.exposure < 1:
            raise ValueError(f"data.exposure is a mean grey level within (0, 1), got {self.exposure!r}")

    @classmethod
    def of(cls, cfg: dict) -> "FrameSpec":
        """From a training config as a checkpoint holds it; one written before ``data.grey``,
        ``data.fit``, ``data.fov`` or ``data.exposure`` existed trained on colour, resized, every
        camera and exposure as it came."""
        data = cfg.get("data", {})
        fov, exposure = data.get("fov"), data.get("exposure")
        return cls(int(cfg["model"]["height"]), int(cfg["model"]["width"]), grey=bool(data.get("grey", False)),
                   fit=str(data.get("fit", "resize")), fov=None if fov is None else (float(fov[0]), float(fov[1])),
                   fov_to=str(data.get("fov_to", "middle")), fov_pad=str(data.get("fov_pad", "none")),
                   exposure=None if exposure is None else float(exposure))

    def window(self, size: tuple[int, int], K: np.ndarray | None = None) -> tuple[int, int, tuple[int, int]]:
        """(top, left, (h, w)) of the part of a ``size`` (H, W) image that becomes the input: all of
        it for ``resize``; for ``crop`` the largest centred window whose aspect is the input's. Given
        the image's intrinsics ``K``, a window whose field of view lies outside ``data.fov`` is scaled
        about its centre to the range (a narrower camera's then reaches beyond the image: negative
        ``top`` and ``left``)."""
        h, w = size
        top, left = 0, 0
        if self.fit == "crop" and w * self.height > h * self.width:
            cw = min(w, round(h * self.width / self.height))
            left, w = (w - cw) // 2, cw
        elif self.fit == "crop":
            ch = min(h, round(w * self.height / self.width))
            top, h = (h - ch) // 2, ch
        z = 1.0 if K is None else self.fov_zoom(w / K[0, 0])
        if z == 1.0:
            return top, left, (h, w)
        zh, zw = round(h * z), round(w * z)
        return top + (h - zh) // 2, left + (w - zw) // 2, (zh, zw)

    def fov_zoom(self, width_over_focal: float) -> float:
        """How much wider (> 1) or narrower a window ``width_over_focal`` focal lengths across (twice
        the tangent of half its field of view) must become to lie within ``data.fov``; 1 inside it."""
        if self.fov is None:
            return 1.0
        lo, hi = (float(np.tan(np.radians(f) / 2)) for f in self.fov)
        half = width_over_focal / 2
        if lo <= half <= hi or (half < lo and self.fov_pad == "none"):
            return 1.0
        target = np.sqrt(lo * hi) if self.fov_to == "middle" else (lo if half < lo else hi)
        return float(target / half)

    def camera(self, cam):
        """The ``recording.Camera`` of the input made from images of ``cam``: the intrinsics follow
        the window and the resize."""
        top, left, size = self.window(cam.size, cam.K)
        return cam.cropped(top, left, size).resized((self.height, self.width))

    def fitted(self, img: np.ndarray, K: np.ndarray | None = None) -> np.ndarray:
        """``img`` cut to :meth:`window` (a view; the whole image for ``resize``); a window that
        reaches beyond the image gets the border ``data.fov_pad`` says."""
        top, left, (h, w) = self.window(img.shape[:2], K)
        H, W = img.shape[:2]
        pad = (max(0, -top), max(0, top + h - H), max(0, -left), max(0, left + w - W))
        if any(pad):
            import cv2

            border = cv2.BORDER_REFLECT_101 if self.fov_pad == "reflect" else cv2.BORDER_CONSTANT
            img = cv2.copyMakeBorder(img, *pad, border, value=0)
            top, left = top + pad[0], left + pad[2]
        return img[top : top + h, left : left + w]


def fov_note(spec: FrameSpec, cam) -> str | None:
    """What ``spec`` does with the field of view of camera ``cam`` (``recording.Camera``), said for a
    user; None where the model knows no range or the camera lies inside it."""
    from .recording import degrees_across

    if spec.fov is None:
        return None
    lo, hi = spec.fov
    deg = degrees_across(spec.window(cam.size)[2][1], cam.K[0, 0])
    if lo <= deg <= hi:
        return None
    after = degrees_across(spec.width, spec.camera(cam).K[0, 0])
    known = f"the camera is {deg:.1f} degrees across, {'wider' if deg > hi else 'narrower'} than the {lo:g}-{hi:g} this model trained on"
    if deg > hi:
        return f"{known}: its centre is cut out to {after:.1f} degrees"
    if spec.fov_pad == "none":
        return f"{known}: used as it comes, its steps tend to read short (clvo adapt learns the camera's scale)"
    return f"{known}: shrunk inside a {spec.fov_pad} border to {after:.1f} degrees"


def exposure_note(spec: FrameSpec, img: np.ndarray, K: np.ndarray | None = None) -> str | None:
    """What ``data.exposure`` does to a recording whose first decoded image is ``img``, said for a
    user where its gain lies outside 0.8-1.25; None where the model names no exposure."""
    import dataclasses

    if spec.exposure is None:
        return None
    level = float(model_input(img, dataclasses.replace(spec, exposure=None), K).mean()) / 255.0
    gain = spec.exposure / max(level, 1e-3)
    if 0.8 <= gain <= 1.25:
        return None
    return (f"the first frame's mean grey is {level:.2f}, {'darker' if gain > 1 else 'brighter'} than the {spec.exposure:.2f} this "
            f"model's training frames had: each frame is brought there by one gain ({gain:.2f} for the first; data.exposure)")


def rgb(img: np.ndarray, grey: bool = False) -> np.ndarray:
    """A decoded BGR or grey image as three RGB channels (grey repeated); ``grey`` turns a colour
    image grey first (OpenCV's BT.601 weights)."""
    import cv2

    if grey and img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    return cv2.cvtColor(img, cv2.COLOR_GRAY2RGB) if img.ndim == 2 else img[..., ::-1]


def exposed(img: np.ndarray, mean: float) -> np.ndarray:
    """``img`` (uint8) times the one gain that makes its mean over pixels and channels ``mean`` (0-1),
    rounded and clipped to uint8: a darker camera's frames brought to the brightness a model trained
    on (where they saturate the mean falls short of it). A black frame stays black."""
    level = float(img.mean()) / 255.0
    if level < 1e-3:
        return img
    return np.clip(img.astype(np.float32) * (mean / level) + 0.5, 0, 255).astype(np.uint8)


def model_input(img: np.ndarray, spec: FrameSpec, K: np.ndarray | None = None) -> np.ndarray:
    """A decoded BGR (or grey) image as the models see it: (H, W, 3) uint8 RGB, fitted as ``spec``
    says (the field of view too, where the image's intrinsics ``K`` are given), area-resampled, and
    brought to ``data.exposure`` where the model names one."""
    import cv2

    img = np.ascontiguousarray(spec.fitted(img, K))
    if img.shape[:2] != (spec.height, spec.width):
        img = cv2.resize(img, (spec.width, spec.height), interpolation=cv2.INTER_AREA)
    img = rgb(img, spec.grey)
    return img if spec.exposure is None else exposed(img, spec.exposure)


def load_frame(path, spec: FrameSpec, K: np.ndarray | None = None) -> np.ndarray:
    """One image file as the models see it (its field of view brought into ``data.fov`` where its
    intrinsics ``K`` are given)."""
    from .recording import read_image

    return model_input(read_image(path), spec, K)


def model_frames(rec, spec: FrameSpec, pipe=None) -> Iterator[tuple[float, np.ndarray]]:
    """(time stamp, (H, W, 3) uint8 RGB) of each frame of the Recording ``rec``, one at a time,
    through ``pipe`` (its ``FramePipeline``, made here when None)."""
    from .convert import FramePipeline

    pipe = pipe or FramePipeline(rec.camera, rec.crop)
    for stamp, (name, img) in zip(rec.stamps, rec.frames.frames()):
        yield float(stamp), model_input(pipe(name, img), spec, pipe.camera.K)
