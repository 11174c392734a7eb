"""A clvo ONNX step graph run by ONNX Runtime, with ``reset`` and ``step`` as the PyTorch models
have them: the LSTM state and the previous frame are kept here, between calls."""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import torch

from .export import METADATA_KEY, require


class OnnxVO:
    def __init__(self, path: str | Path, threads: int | None = None):
        ort = require("onnxruntime")
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads or torch.get_num_threads()
        self.session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        shapes = {i.name: i.shape for i in self.session.get_inputs()}
        if set(shapes) != {"prev", "frame", "h", "c"} or METADATA_KEY not in self.session.get_modelmeta().custom_metadata_map:
            raise ValueError(f"is an ONNX model but not a clvo step graph (inputs {sorted(shapes)}); make one with clvo export")
        layers, _, hidden = shapes["h"]
        _, _, height, width = shapes["frame"]
        self.config = SimpleNamespace(height=height, width=width, lstm_layers=layers, lstm_hidden=hidden)
        self.reset()

    def reset(self) -> None:
        self._last = None
        zeros = np.zeros((self.config.lstm_layers, 1, self.config.lstm_hidden), np.float32)
        self._state = (zeros, zeros)

    def step(self, frame: torch.Tensor) -> torch.Tensor | None:
        """One normalised frame (1, 3, H, W) -> its pose relative to the previous frame (1, 6),
        or None for the first frame."""
        frame = np.ascontiguousarray(frame.detach().cpu().numpy(), np.float32)
        if frame.shape != (1, 3, self.config.height, self.config.width):
            raise ValueError(f"frame must be (1, 3, {self.config.height}, {self.config.width}), got {frame.shape}")
        if self._last is None:
            self._last = frame
            return None
        pose, h, c = self.session.run(None, {"prev": self._last, "frame": frame, "h": self._state[0], "c": self._state[1]})
        self._last, self._state = frame, (h, c)
        return torch.from_numpy(pose)


def load_onnx(path: str | Path) -> tuple[OnnxVO, dict]:
    """(OnnxVO, its metadata: the run's ``config`` dict and its image ``normalizer`` state) from a
    file ``clvo export`` wrote."""
    from ..io import FormatError

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such ONNX file")
    try:
        vo = OnnxVO(path)
    except ValueError as exc:
        raise FormatError(path, None, str(exc)) from None
    except Exception as exc:  # ONNX Runtime raises its own Fail / InvalidProtobuf
        raise FormatError(path, None, f"is not an ONNX model ONNX Runtime can run ({str(exc).splitlines()[0][:200]})") from None
    return vo, json.loads(vo.session.get_modelmeta().custom_metadata_map[METADATA_KEY])


def require_cpu(device) -> None:
    """ONNX Runtime runs here on the CPU: any other ``--device`` is an error, not ignored."""
    if str(device) not in ("auto", "cpu"):
        raise ValueError(f"--runtime onnx runs on the CPU; --device {device} needs --runtime torch")


def onnx_of(model, normalizer_state: dict, config: dict, device: str = "cpu") -> OnnxVO:
    """A trained PyTorch model as an ``OnnxVO``, exported to a temporary file (what ``clvo export``
    writes, kept only as long as the session needs it)."""
    import tempfile

    from .export import export_onnx

    require_cpu(device)
    with tempfile.TemporaryDirectory() as tmp:
        return load_onnx(export_onnx(model, Path(tmp) / "model.onnx", {"config": config, "normalizer": normalizer_state}))[0]
