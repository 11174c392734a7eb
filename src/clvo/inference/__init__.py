"""Trained models for inference outside training: ONNX export and an ONNX Runtime stepper that
streams frames as ``model.step`` does, for fast inference on a CPU."""

from .export import export_onnx
from .onnx_vo import OnnxVO, load_onnx, onnx_of, require_cpu

__all__ = ["OnnxVO", "export_onnx", "load_onnx", "onnx_of", "require_cpu"]
