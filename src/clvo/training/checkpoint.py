"""Trained models from ``clvo train`` checkpoints, without Lightning (for eval and infer)."""

from pathlib import Path

import torch

from ..models import ModelConfig, build_model
from ..models.checkpoints import clvo_model_state, safe_load  # noqa: F401  (safe_load re-exported for callers of training.checkpoint)
from .subtrajectories import Normalizer


def load_trained(path: str | Path, device: str = "cpu"):
    """(model in eval mode on ``device``, its Normalizer, the run's config dict) from a ``.ckpt``
    file, loaded without unpickling code (:func:`safe_load`); ``device`` as
    :func:`clvo.models.device.resolve_device` takes it."""
    from ..io import FormatError
    from ..models.device import resolve_device

    path = Path(path)
    device = resolve_device(str(device))
    ckpt = safe_load(path, "cpu")
    if not isinstance(ckpt.get("clvo"), dict) or "config" not in ckpt["clvo"] or "state_dict" not in ckpt:
        raise FormatError(path, None, "is not a clvo training checkpoint (no 'clvo' config and state_dict; FlowNet2 weights go in "
                          "flownet2_css= of a training config)")
    cfg = ckpt["clvo"]["config"]
    mc = {k: v for k, v in cfg["model"].items() if k in ModelConfig.__dataclass_fields__}
    model = build_model(ModelConfig(**mc))
    state = clvo_model_state(ckpt["state_dict"])
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        detail = next((ln.strip() for ln in str(exc).splitlines()[1:] if ln.strip()), str(exc))
        raise FormatError(path, None, f"holds weights of another model or size than its config says ({detail[:200]})") from None
    return model.eval().to(device), Normalizer.from_state(ckpt["clvo"]["normalizer"]), cfg


def slim(source: dict, state: dict, half: bool = False, **extra) -> dict:
    """A checkpoint dict holding ``source``'s clvo entry (config, normaliser; ``extra`` added to it)
    and ``state`` as the model's weights, without optimiser or Lightning state; float16 weights
    with ``half`` (``load_trained`` returns float32 either way)."""
    cast = (lambda v: v.half() if v.is_floating_point() else v) if half else (lambda v: v)
    return {"clvo": {**source["clvo"], **extra}, "state_dict": {f"model.{k}": cast(v.detach().cpu()) for k, v in state.items()}}


def export_checkpoint(source_path: str | Path, out: str | Path, half: bool | None = True, state: dict | None = None, **extra) -> Path:
    """``source_path`` (a clvo checkpoint) as a slim checkpoint (see :func:`slim`): its own weights
    or ``state`` (a model's state_dict, e.g. after ``clvo adapt``), float16 with ``half``, in the
    source's precision with ``half=None``; ``extra`` goes into the clvo entry. The shipped
    ``weights/clvo_tiny_synth.ckpt`` is written so (float16), and ``clvo adapt``'s ``adapted.ckpt``
    (float32: its adapted weights are off a float16 file's grid)."""
    from ..io.atomic import atomic_torch_save

    source = safe_load(source_path)
    if half is None:
        half = any(v.dtype == torch.float16 for v in source["state_dict"].values())
    if state is None:
        state = clvo_model_state(source["state_dict"])
    return atomic_torch_save(slim(source, state, half, **extra), out)


def tested_checkpoint(path: str | Path) -> dict:
    """Which weights a ``clvo train`` checkpoint holds, for the record of a tested run: the epoch
    (1-based) and optimizer step it was written after, the curriculum stage that epoch trained
    (its alpha and window, Eq. 3-6) and the epoch within it, the validation loss, and the value
    of ``best.ckpt``'s monitor (validation t_err, or the loss where the validation sequences are
    under 100 m)."""
    path = Path(path)
    ckpt = safe_load(path, "cpu", mmap=True)  # metadata only: a full-size checkpoint's weights (0.95 GB) stay on disk
    state = ckpt.get("clvo", {}).get("curriculum", {})
    history = state.get("history") or [{}]
    last = history[-1]
    stage = (state.get("stages") or [{}])[last["stage"]] if "stage" in last else {}
    saved = ckpt.get("clvo", {}).get("monitor") or {}
    monitor, value = saved.get("name"), saved.get("value")
    if monitor is None:  # a checkpoint written before clvo recorded its monitor: the callback's state
        for k, v in (ckpt.get("callbacks") or {}).items():
            if k.startswith("ModelCheckpoint") and isinstance(v, dict) and v.get("monitor"):
                monitor, score = v["monitor"], v.get("current_score")
                value = None if score is None else float(score)
    rule = ckpt.get("clvo", {}).get("config", {}).get("checkpoint_rule", "best")
    return {"file": path.name, "rule": rule, "epoch": int(ckpt["epoch"]) + 1, "global_step": int(ckpt["global_step"]), "stage": last.get("stage"),
            "alpha": stage.get("alpha"), "window": stage.get("window"), "epoch_in_stage": last.get("epoch_in_stage"),
            "val_loss": last.get("val_loss"), "monitor": monitor, "monitor_value": value}
