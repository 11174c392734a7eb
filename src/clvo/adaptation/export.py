"""The adapted model written as a slim checkpoint that ``clvo infer``, ``eval`` and ``adapt`` read."""

from pathlib import Path

import torch

from ..io.atomic import atomic_torch_save
from ..models.checkpoints import safe_load
from ..training.checkpoint import slim


def save_adapted(source_path: str | Path, model, out: str | Path, log: dict) -> Path:
    """``model``'s weights under ``source_path``'s config, with the adaptation's log in ``clvo.adapted``."""
    source = safe_load(source_path)
    half = any(v.dtype == torch.float16 for v in source["state_dict"].values())
    return atomic_torch_save(slim(source, model.state_dict(), half, adapted=log), out)
