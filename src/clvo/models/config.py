"""Model sizes as configuration: one code path, ``full`` (the paper's) and ``tiny`` (a CPU)."""

from dataclasses import dataclass, replace


@dataclass
class ModelConfig:
    """Architecture settings; ``full`` is the paper's (192 x 640 input, a multiple of 64 as the
    FlowNet decoders need, NVIDIA's widths, LSTM 1000), ``tiny`` trains on two CPU cores."""

    name: str = "clvo"  # clvo | deepvo
    size: str = "full"
    height: int = 192
    width: int = 640
    width_mult: float = 1.0
    max_displacement: int = 20
    stride2: int = 2
    lstm_hidden: int = 1000
    lstm_layers: int = 2
    dropout: float = 0.2
    freeze_flow: bool = False  # the flow network (CL-VO's cascade, DeepVO's encoder) is not trained
    corr_impl: str = "auto"
    grad_checkpoint: bool = False  # recompute the fine-tuned cascade's stages in backward instead of keeping their activations


SIZES = {
    "full": dict(height=192, width=640, width_mult=1.0, max_displacement=20, lstm_hidden=1000),
    "tiny": dict(height=64, width=192, width_mult=0.25, max_displacement=8, lstm_hidden=256),
}


def model_config(name: str = "clvo", size: str = "full", **overrides) -> ModelConfig:
    if size not in SIZES:
        raise ValueError(f"size must be one of {sorted(SIZES)}, got {size!r}")
    cfg = replace(ModelConfig(name=name, size=size), **SIZES[size])
    cfg = replace(cfg, **overrides)
    if cfg.height % 64 or cfg.width % 64:
        raise ValueError(f"input {cfg.height}x{cfg.width}: both sides must be multiples of 64 for the FlowNet encoders and decoders")
    return cfg
