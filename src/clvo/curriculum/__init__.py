"""The geometry-aware curriculum (paper Sec. III-C): stages of (alpha, w), switched when the
validation loss stops improving."""

from .schedule import PRESETS, Curriculum, Stage, preset

__all__ = ["PRESETS", "Curriculum", "Stage", "preset"]
