"""Trained models from ``clvo train`` checkpoints, without Lightning (for eval and infer)."""

from pathlib import Path

import torch

from ..data.subtrajectories import Normalizer
from ..models import ModelConfig, build_model


def atomic_torch_save(obj, path: str | Path) -> Path:
    """``torch.save`` to a temporary file, then rename: a kill never leaves a half-written file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    tmp.replace(path)
    return path


def load_trained(path: str | Path, device: str = "cpu"):
    """(model in eval mode, its Normalizer, the run's config dict) from a ``.ckpt`` file.

    The file is unpickled: load checkpoints you made or trust.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such checkpoint")
    ckpt = torch.load(path, map_location=device, weights_only=False)
    if "clvo" not in ckpt:
        raise ValueError(f"{path}: not a clvo training checkpoint (no 'clvo' entry)")
    cfg = ckpt["clvo"]["config"]
    mc = {k: v for k, v in cfg["model"].items() if k in ModelConfig.__dataclass_fields__}
    model = build_model(ModelConfig(**mc))
    state = {k.removeprefix("model."): v for k, v in ckpt["state_dict"].items() if k.startswith("model.")}
    model.load_state_dict(state, strict=True)
    return model.eval().to(device), Normalizer.from_state(ckpt["clvo"]["normalizer"]), cfg
