"""NVIDIA FlowNet2 checkpoints: load them as clvo modules, or copy FlowNet2-CSS into CL-VO."""

from pathlib import Path

import torch

from .flownet import FlowNet2C, FlowNet2CS, FlowNet2CSS, FlowNet2S
from .vo import CLVO, DeepVO


def safe_load(path: str | Path, device: str = "cpu", what: str = "checkpoint", mmap: bool = False) -> dict:
    """``torch.load`` restricted to tensors and plain containers (``weights_only=True``): a file that
    would run code when unpickled is refused, not executed. Empty, truncated and foreign files are
    a FormatError naming the file. ``mmap`` maps the tensors instead of reading them (zip-format
    files, as clvo writes them), for callers that want only the metadata."""
    import pickle
    import zipfile

    from ..io import FormatError

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such {what}")
    if path.stat().st_size == 0:
        raise FormatError(path, None, f"is empty (0 bytes): not a {what}; copy it again")
    try:
        obj = torch.load(path, map_location=device, weights_only=True, mmap=mmap)
    except pickle.UnpicklingError as exc:
        first = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        raise FormatError(path, None, f"refused: it holds objects other than tensors and plain containers, which loading would "
                          f"execute ({first[:160]}); load only {what}s you made or trust") from None
    except (EOFError, RuntimeError, OSError, zipfile.BadZipFile, ValueError) as exc:
        raise FormatError(path, None, f"cannot be read as a {what}: truncated or not a PyTorch file ({type(exc).__name__}: "
                          f"{str(exc).splitlines()[0][:120] if str(exc) else ''}); copy it again") from None
    if not isinstance(obj, dict):
        raise FormatError(path, None, f"holds a {type(obj).__name__}, not a {what} dictionary")
    return obj


def _checkpoint_object(path_or_state):
    """What a checkpoint file holds (loaded once, safely), or the object itself if it is not a path."""
    if not isinstance(path_or_state, (str, Path)):
        return path_or_state
    return safe_load(path_or_state)


def read_state_dict(path_or_state) -> dict:
    """A state dict from a ``.pth.tar`` ({'state_dict': ...}) or a bare state dict (file or dict)."""
    obj = _checkpoint_object(path_or_state)
    if isinstance(obj, dict) and "state_dict" in obj:
        obj = obj["state_dict"]
    if not isinstance(obj, dict) or not all(isinstance(v, torch.Tensor) for v in obj.values()):
        raise ValueError("checkpoint holds no state dict of tensors")
    return {k.removeprefix("module."): v for k, v in obj.items()}


def flownet2_class(state: dict):
    """The wrapper class whose parameter names these are."""
    if any(k.startswith("flownets_2.") for k in state):
        return FlowNet2CSS
    if any(k.startswith("flownets_1.") for k in state):
        return FlowNet2CS
    if "conv_redir.0.weight" in state:
        return FlowNet2C
    if "conv1.0.weight" in state and state["conv1.0.weight"].shape[1] == 6:
        return FlowNet2S
    prefixes = sorted({k.split(".")[0] for k in state})[:8]
    raise ValueError(f"not a FlowNet2-C, -S, -CS or -CSS state dict (top-level names: {prefixes})")


def clvo_model_state(state: dict) -> dict:
    """The model's weights in a clvo training checkpoint's state dict: its ``model.`` entries, the
    prefix removed (Lightning's module holds the model as ``model``)."""
    return {k.removeprefix("model."): v for k, v in state.items() if k.startswith("model.")}


def _load_strict(module: torch.nn.Module, state: dict, what: str) -> None:
    own = module.state_dict()
    missing = [k for k in own if k not in state]
    unexpected = [k for k in state if k not in own]
    shape = [f"{k}: checkpoint {tuple(state[k].shape)} vs model {tuple(own[k].shape)}" for k in own if k in state and state[k].shape != own[k].shape]
    if missing or unexpected or shape:
        parts = []
        if missing:
            parts.append(f"missing {len(missing)} keys (e.g. {missing[:3]})")
        if unexpected:
            parts.append(f"unexpected {len(unexpected)} keys (e.g. {unexpected[:3]})")
        if shape:
            parts.append(f"{len(shape)} shape mismatches (e.g. {shape[:2]})")
        raise ValueError(f"{what}: " + "; ".join(parts))
    module.load_state_dict(state, strict=True)


def flownet2_geometry(state: dict, meta: dict | None = None) -> dict:
    """Constructor settings (``width``, and for FlowNet2-C based classes ``max_displacement`` and
    ``stride2``) of the network whose state dict this is: from clvo's ``meta`` where given, else
    read off the shapes (NVIDIA's own checkpoints give width 1, displacement 20, stride 2)."""
    cls = flownet2_class(state)
    prefix = "flownetc." if cls in (FlowNet2CS, FlowNet2CSS) else ""
    conv1 = state[f"{prefix}conv1.0.weight"]
    width = 1.0 if conv1.shape[0] == 64 else conv1.shape[0] / 64
    geo = {"width": width}
    if cls is not FlowNet2S:
        meta = meta or {}
        stride2 = int(meta.get("stride2", 2))
        n_corr = state[f"{prefix}conv3_1.0.weight"].shape[1] - state[f"{prefix}conv_redir.0.weight"].shape[0]
        r = (round(n_corr**0.5) - 1) // 2
        geo.update(max_displacement=int(meta.get("max_displacement", r * stride2)), stride2=stride2)
    return geo


def load_flownet2(path_or_state):
    """NVIDIA's FlowNet2-C/-S/-CS/-CSS checkpoint (or one ``clvo pretrain-flow`` wrote, of any
    width) as the matching clvo module, in eval mode.

    Its forward takes NVIDIA's layout (B, 3, 2, H, W) in 0..255 and returns the flow (B, 2, H, W)
    in pixels.
    """
    from ..io import FormatError

    obj = _checkpoint_object(path_or_state)
    state = read_state_dict(obj)
    try:
        cls = flownet2_class(state)
    except ValueError as exc:
        if not isinstance(path_or_state, (str, Path)):
            raise
        clvo = obj.get("clvo") if isinstance(obj, dict) else None
        if isinstance(clvo, dict) and "config" in clvo:
            raise FormatError(path_or_state, None, "is a clvo VO checkpoint (clvo train, clvo adapt), which clvo infer, eval and "
                              "adapt read; this wants FlowNet2 weights (NVIDIA's, or clvo pretrain-flow's)") from None
        raise FormatError(path_or_state, None, str(exc)) from None
    model = cls(**flownet2_geometry(state, flownet2_meta(obj)))
    _load_strict(model, {k: v.float() for k, v in state.items()}, f"{cls.__name__} checkpoint")
    return model.eval()


def flownet2_meta(path_or_state) -> dict:
    """The ``clvo`` entry ``save_flownet2`` adds (constructor settings, training input size);
    empty for NVIDIA's own checkpoints and bare state dicts."""
    obj = _checkpoint_object(path_or_state)
    return obj.get("clvo", {}) if isinstance(obj, dict) and "state_dict" in obj else {}


def save_flownet2(model: torch.nn.Module, path: str | Path, epoch: int = 0, best_epe: float = float("nan"), half: bool = False,
                  meta: dict | None = None) -> Path:
    """A checkpoint in NVIDIA's layout (``{'arch', 'epoch', 'state_dict', 'best_EPE'}``, the keys
    flownet2-pytorch writes and reads), plus a ``clvo`` entry with the constructor settings that
    NVIDIA's loader ignores. ``half`` stores float16 weights (``load_flownet2`` returns float32)."""
    from ..io.atomic import atomic_torch_save

    state = {k: (v.detach().half() if half else v.detach().float()).cpu().contiguous() for k, v in model.state_dict().items()}
    geo = flownet2_geometry(state)
    corr = getattr(getattr(model, "flownetc", model), "corr", None)
    if corr is not None:
        geo.update(max_displacement=corr.max_displacement, stride2=corr.stride2)
    obj = {"arch": type(model).__name__, "epoch": int(epoch), "state_dict": state, "best_EPE": float(best_epe), "clvo": dict(geo, **(meta or {}))}
    return atomic_torch_save(obj, path)


def copy_flownet2css_into_clvo(model: CLVO, path_or_state) -> list[str]:
    """Start CL-VO's flow cascade from FlowNet2-CSS weights (all of C and S1, S2's encoder), or
    from the cascade of a trained CL-VO (a ``clvo train`` or shipped ``.ckpt``), e.g. to train a
    new pose head on the cascade the shipped model froze.

    Returns the keys copied. The widths must agree: NVIDIA's for ``size='full'``, a tiny
    ``clvo pretrain-flow`` checkpoint for ``size='tiny'``.
    """
    state = read_state_dict(path_or_state)
    if any(k.startswith("model.flownetc.") for k in state):
        state = clvo_model_state(state)
    elif flownet2_class(state) is not FlowNet2CSS:
        raise ValueError("CL-VO's cascade starts from a FlowNet2-CSS checkpoint or a CL-VO checkpoint")
    own = {k: v for k, v in model.state_dict().items() if k.split(".")[0] in ("flownetc", "flownets_1", "flownets_2")}
    subset = {k: state[k].float() for k in own if k in state}
    flow = torch.nn.ModuleDict({"flownetc": model.flownetc, "flownets_1": model.flownets_1, "flownets_2": model.flownets_2})
    _load_strict(flow, subset, "FlowNet2-CSS into CL-VO")
    return sorted(subset)


def copy_flownets_into_deepvo(model: DeepVO, path_or_state) -> list[str]:
    """Start DeepVO's encoder (conv1..conv6) from FlowNet2-S weights, as Wang et al. start it from
    FlowNetS: ``clvo pretrain-flow network=s`` (tiny) for ``size='tiny'``, NVIDIA's for ``full``.
    Returns the keys copied."""
    state = read_state_dict(path_or_state)
    if flownet2_class(state) is not FlowNet2S:
        raise ValueError("DeepVO's encoder starts from a FlowNet2-S checkpoint (clvo pretrain-flow network=s)")
    own = model.encoder.state_dict()
    _load_strict(model.encoder, {k: state[k].float() for k in own if k in state}, "FlowNet2-S into DeepVO")
    return sorted(f"encoder.{k}" for k in own)
