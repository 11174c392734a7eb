"""The one way frames reach a model: a recording's images decoded by ``recording.read_image``,
undistorted and cropped as the recording says (``convert.FramePipeline``), then made what the
models see (``model_input``: three RGB channels, area-resampled to the model's input size).
Training's frame cache, ``clvo infer``, ``eval``, ``adapt``, ``flow-eval`` and the test predictions
of ``clvo reproduce`` all read through here, so a model meets at inference the tensors it was
trained on."""

from collections.abc import Iterator

import numpy as np


def rgb(img: np.ndarray) -> np.ndarray:
    """A decoded BGR or grey image as three RGB channels (grey repeated)."""
    import cv2

    return cv2.cvtColor(img, cv2.COLOR_GRAY2RGB) if img.ndim == 2 else img[..., ::-1]


def model_input(img: np.ndarray, height: int, width: int) -> np.ndarray:
    """A decoded BGR (or grey) image as the models see it: (H, W, 3) uint8 RGB, area-resampled."""
    import cv2

    if img.shape[:2] != (height, width):
        img = cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)
    return rgb(img)


def load_frame(path, height: int, width: int) -> np.ndarray:
    """One image file as the models see it."""
    from .recording import read_image

    return model_input(read_image(path), height, width)


def model_frames(rec, height: int, width: int) -> Iterator[tuple[float, np.ndarray]]:
    """(time stamp, (H, W, 3) uint8 RGB) of each frame of the Recording ``rec``, one at a time."""
    from .convert import FramePipeline

    pipe = FramePipeline(rec.camera, rec.crop)
    for stamp, (name, img) in zip(rec.stamps, rec.frames.frames()):
        yield float(stamp), model_input(pipe(name, img), height, width)
