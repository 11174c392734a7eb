"""Trained models from ``clvo train`` checkpoints, without Lightning (for eval and infer)."""

from pathlib import Path

from ..data.subtrajectories import Normalizer
from ..models import ModelConfig, build_model
from ..models.checkpoints import safe_load  # noqa: F401  (re-exported for callers of training.checkpoint)


def load_trained(path: str | Path, device: str = "cpu"):
    """(model in eval mode, its Normalizer, the run's config dict) from a ``.ckpt`` file, loaded
    without unpickling code (:func:`safe_load`)."""
    from ..io import FormatError

    path = Path(path)
    ckpt = safe_load(path, device)
    if not isinstance(ckpt.get("clvo"), dict) or "config" not in ckpt["clvo"] or "state_dict" not in ckpt:
        raise FormatError(path, None, "is not a clvo training checkpoint (no 'clvo' config and state_dict; FlowNet2 weights go in "
                          "flownet2_css= of a training config)")
    cfg = ckpt["clvo"]["config"]
    mc = {k: v for k, v in cfg["model"].items() if k in ModelConfig.__dataclass_fields__}
    model = build_model(ModelConfig(**mc))
    state = {k.removeprefix("model."): v for k, v in ckpt["state_dict"].items() if k.startswith("model.")}
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        detail = next((ln.strip() for ln in str(exc).splitlines()[1:] if ln.strip()), str(exc))
        raise FormatError(path, None, f"holds weights of another model or size than its config says ({detail[:200]})") from None
    return model.eval().to(device), Normalizer.from_state(ckpt["clvo"]["normalizer"]), cfg
