"""CL-VO or DeepVO as one ONNX graph of one streaming step: (previous frame, frame, LSTM state)
-> (relative pose, LSTM state). The cascade, the LSTM (Eq. 7-9) and the regressor are all in
it; the state is carried by the caller between calls, as ``_SequenceVO.step`` carries it."""

import contextlib
import io
import json
import logging
import warnings
from pathlib import Path

import torch
import torch.nn as nn

METADATA_KEY = "clvo"
OPSET = 18


def require(module: str):
    """Import one of the ``onnx`` extra's packages, or say how to install them."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{module} is not installed: ONNX export and inference need clvo's onnx extra "
                          "(pip install -e '.[onnx]': onnx, onnxscript, onnxruntime)") from None


class StreamingStep(nn.Module):
    """``model.forward`` on one pair with its LSTM state in and out, batch 1."""

    def __init__(self, model: nn.Module):
        super().__init__()
        self.model = model

    def forward(self, prev: torch.Tensor, frame: torch.Tensor, h: torch.Tensor, c: torch.Tensor):
        poses, (h, c) = self.model(torch.stack([prev, frame], 1), (h, c), return_state=True)
        return poses[:, 0], h, c


def step_inputs(model: nn.Module) -> tuple[torch.Tensor, ...]:
    """Example inputs of the step graph: two (1, 3, H, W) frames and zero (layers, 1, hidden) states."""
    cfg = model.config
    frames = torch.zeros(2, 1, 3, cfg.height, cfg.width)
    state = torch.zeros(2, cfg.lstm_layers, 1, cfg.lstm_hidden)
    return frames[0], frames[1], state[0], state[1]


def export_onnx(model: nn.Module, out: str | Path, metadata: dict | None = None) -> Path:
    """Write ``model`` (eval mode, CPU, float32) as an ONNX step graph to ``out``, with
    ``metadata`` (the run's config and normaliser, JSON) in the file's metadata under ``clvo``;
    the file appears only once complete."""
    onnx = require("onnx")
    require("onnxscript")  # torch.onnx's exporter
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial")
    step = StreamingStep(model.float().cpu().eval())
    try:
        log = logging.getLogger("torch.onnx")
        level = log.level
        log.setLevel(logging.ERROR)  # torchvision's ops are not registered: said for every export
        try:
            with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
                warnings.simplefilter("ignore")
                program = torch.onnx.export(step, step_inputs(model), input_names=["prev", "frame", "h", "c"],
                                            output_names=["pose", "h_out", "c_out"], dynamo=True, opset_version=OPSET)
        finally:
            log.setLevel(level)
        proto = program.model_proto
        onnx.helper.set_model_props(proto, {METADATA_KEY: json.dumps(metadata or {})})
        onnx.save_model(proto, tmp)
        tmp.replace(out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out
