"""A procedural world with exact ground truth, ray cast on the CPU and written in KITTI's layout.

``motion`` makes camera paths (car, walk, replay of a real trajectory), ``world`` builds textured
primitives around a path, ``render`` ray casts them, ``photometric`` adds camera effects, and
``generate`` writes sequences with poses, calibration, time stamps, depth and optical flow.
"""

from .camera import Camera, kitti_camera
from .generate import SynthConfig, generate_dataset, render_sequence
from .motion import CameraPath, car_path, replay_path, walk_path
from .render import Renderer
from .world import World, build_world

__all__ = [
    "Camera",
    "CameraPath",
    "Renderer",
    "SynthConfig",
    "World",
    "build_world",
    "car_path",
    "generate_dataset",
    "kitti_camera",
    "render_sequence",
    "replay_path",
    "walk_path",
]
