"""Typed configuration of ``clvo pretrain-flow``: FlowNet2's stacked schedule on rendered pairs.

FlowNet2 (Ilg et al. 2017) trains FlowNet2-C alone, then stacks the first FlowNet-S on it with C
frozen (CS), then the second with C and S1 frozen (CSS), each with Adam at 1e-4, the multi-scale
loss and a learning rate halved at fixed steps. Steps here are scaled to rendered data sets.
``network: s`` trains one FlowNet2-S on the stacked pair instead (stage S): DeepVO's encoder, so
that DeepVO can start from flow pretraining on the same pairs as CL-VO's cascade.
"""

from dataclasses import dataclass, field
from pathlib import Path

import yaml
from omegaconf import OmegaConf

from ..models.config import SIZES
from .config import bad_override, deterministic_mode, sequence_names
from .config import save_config as save_flow_config  # noqa: F401  (one YAML writer for every run config)
from .flow_pairs import FlowAugment

_MISSING = object()


@dataclass
class FlowSet:
    """One rendered data set: its root, the sequences to train on and those to validate on."""

    root: str = "runs/synth-flow"
    train: list[str] = field(default_factory=lambda: ["00", "01", "02", "03", "04", "05", "06"])
    val: list[str] = field(default_factory=lambda: ["07"])


@dataclass
class FlowStage:
    name: str = "C"  # C | CS | CSS: the network trained in this stage (the ones before it frozen); S for network s
    steps: int = 1000
    lr: float = 1e-4
    halve_at: list[float] = field(default_factory=lambda: [0.5, 0.7, 0.9])  # fractions of the stage's steps


@dataclass
class FlowPretrainConfig:
    network: str = "css"  # css: FlowNet2-CSS, CL-VO's cascade (stages C, CS, CSS) | s: FlowNet2-S, DeepVO's encoder (stage S)
    size: str = "full"  # full (NVIDIA's widths) | tiny
    height: int = 0  # 0 = the size's input height
    width: int = 0
    sets: list[FlowSet] = field(default_factory=lambda: [FlowSet()])
    stages: list[FlowStage] = field(default_factory=lambda: [FlowStage("C"), FlowStage("CS"), FlowStage("CSS")])
    batch_size: int = 8
    num_workers: int = 0
    augment: FlowAugment = field(default_factory=FlowAugment)
    val_every: int = 250  # steps between validations (and last-checkpoints)
    val_pairs: int = 200  # validation pairs per validation, the first of the val sequences
    cache_dir: str = "runs/cache"
    seed: int = 0
    out: str = "runs/flownet2_pretrain"
    accelerator: str = "auto"
    devices: str = "auto"
    progress: bool = True
    deterministic: str = "warn"  # true | warn | false, as in a training config
    half: bool = False  # store the final checkpoint's weights in float16
    init: str = ""  # a checkpoint of this network and size to start every stage's network from (fine-tuning a prior), "" = scratch

    def geometry(self) -> dict:
        s = SIZES[self.size]
        return {"width": s["width_mult"], "max_displacement": s["max_displacement"], "stride2": 2}

    def input_size(self) -> tuple[int, int]:
        s = SIZES[self.size]
        return self.height or s["height"], self.width or s["width"]


def load_flow_config(path: str | None = None, overrides: list[str] | None = None) -> FlowPretrainConfig:
    """Defaults < YAML < ``key=value`` overrides; an unknown key or bad value names itself."""
    from omegaconf.errors import OmegaConfBaseException

    if path and not Path(path).is_file():
        raise FileNotFoundError(f"{path}: no such config file")
    for o in overrides or []:
        if "=" not in o:
            raise ValueError(f"override {o!r} is not key=value")
    try:
        merged = OmegaConf.merge(OmegaConf.structured(FlowPretrainConfig), *([OmegaConf.load(path)] if path else []))
        for o in overrides or []:  # one at a time: keys may index lists (stages.0.steps=500)
            key, value = o.split("=", 1)
            if OmegaConf.select(merged, key, default=_MISSING) is _MISSING:
                raise ValueError(f"config{' ' + str(path) if path else ''}: no key {key}")
            try:
                parsed = yaml.safe_load(value)
            except yaml.YAMLError as exc:
                raise bad_override(o, exc) from None
            OmegaConf.update(merged, key, parsed, merge=True)
        cfg: FlowPretrainConfig = OmegaConf.to_object(merged)
    except OmegaConfBaseException as exc:
        key = getattr(exc, "full_key", None)
        raise ValueError(f"config{' ' + str(path) if path else ''}{', key ' + str(key) if key else ''}: {str(exc).splitlines()[0]}") from None
    if cfg.size not in SIZES:
        raise ValueError(f"size must be one of {sorted(SIZES)}, got {cfg.size!r}")
    deterministic_mode(cfg.deterministic)
    names = [s.name for s in cfg.stages]
    if cfg.network not in ("css", "s"):
        raise ValueError(f"network must be css (FlowNet2-CSS) or s (FlowNet2-S), got {cfg.network!r}")
    if cfg.network == "s" and names != ["S"]:
        raise ValueError(f"network s trains one stage, S (stages=[{{name: S, steps: N}}]), got {names}")
    if cfg.network == "css" and (not names or names != ["C", "CS", "CSS"][: len(names)]):
        raise ValueError(f"stages must be C, then CS, then CSS (a prefix of them), got {names}")
    for fs in cfg.sets:
        fs.train, fs.val = sequence_names(fs.train), sequence_names(fs.val)
    h, w = cfg.input_size()
    if h % 64 or w % 64:
        raise ValueError(f"input {h}x{w}: both sides must be multiples of 64")
    return cfg
