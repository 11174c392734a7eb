"""Rotations and rigid transforms: pose 6-vectors, 4x4 matrices, composition (paper Eq. 1 and 10).

The functions exported here are torch, batched over any leading dimensions, differentiable, in
float32 and float64, for the models and losses; they are imported on first use, so that
``clvo.geometry.np_se3`` (the numpy twins, for files, metrics, baselines and the renderer) and
``clvo.geometry.geodetic`` (GPS) can be used without importing torch.
"""

import importlib

_EXPORTS = {
    "skew": "so3",
    "euler_to_matrix": "so3",
    "matrix_to_euler": "so3",
    "axis_angle_to_matrix": "so3",
    "matrix_to_axis_angle": "so3",
    "pose_to_matrix": "se3",
    "matrix_to_pose": "se3",
    "invert": "se3",
    "relative_poses": "se3",
    "compose_trajectory": "se3",
    "windowed_composition": "se3",
    "windowed_composite_poses": "se3",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        module = importlib.import_module(f"{__name__}.{_EXPORTS[name]}")
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
