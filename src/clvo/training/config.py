"""Typed run configuration, read from YAML and overridden from the command line (OmegaConf).

The defaults are the paper's KITTI settings (Sec. IV-D): Adam at 1e-3, dropout 0.2,
delta / zeta = 1 / 100, 10 random sub-trajectories per training sequence per epoch, the GA-CL
curriculum alpha 1 -> 0.5 -> 0.1 with w = 2 and up to 200 epochs a stage.
"""

from dataclasses import dataclass, field
from pathlib import Path

import yaml
from omegaconf import OmegaConf

from ..models.config import SIZES, ModelConfig
from ..recordings.frames import FrameSpec
from .subtrajectories import Augment


@dataclass
class DataConfig:
    """Train / validation / test split. Validation (stage switches, the stage-best restore,
    ``best.ckpt``) uses the ``val`` sequences and, with ``val_from_train`` > 0, that last share of
    every training sequence, which training then never draws from. The ``test`` sequences are
    never loaded by training: only ``clvo eval`` and ``clvo reproduce`` read them. The paper's
    KITTI split is the default: train 00 01 02 08 09, test 03-07 and 10, validation from the last
    tenth of the training sequences."""

    root: str = "runs/synth-demo"
    train: list[str] = field(default_factory=lambda: ["00", "01", "02", "08", "09"])
    val: list[str] = field(default_factory=list)
    val_from_train: float = 0.1
    test: list[str] = field(default_factory=lambda: ["03", "04", "05", "06", "07", "10"])
    camera: str = "auto"
    grey: bool = False  # frames grey in all three channels (recordings.frames.FrameSpec), here and at inference
    fit: str = "resize"  # resize: the whole image, stretched to the input; crop: its centred window of the input's aspect, resized
    fov: list[float] | None = None  # [narrowest, widest] degrees across at the input; a camera outside it is brought to it (FrameSpec)
    fov_to: str = "middle"  # middle: the range's middle; bound: its nearest end
    fov_pad: str = "none"  # a narrower camera: none (left as it is), or shrunk inside a border: reflect, constant (black)
    exposure: float | None = None  # the mean grey level (0-1) one gain brings each frame to (FrameSpec); None: as it comes
    per_sequence: int = 10
    min_len: int = 5
    max_len: int = 10
    val_len: int = 20
    batch_size: int = 4
    num_workers: int = 0
    cache_dir: str = "runs/cache"
    normalize_std: bool = False
    augment: Augment = field(default_factory=Augment)


@dataclass
class LossConfig:
    delta: float = 1.0
    zeta: float = 100.0


@dataclass
class CurriculumConfig:
    preset: str = "ga-cl"
    window: int = 2
    max_epochs: int = 200
    patience: int = 10
    ramp_epochs: int = 0
    fresh_optimizer: bool = True  # each stage starts Adam and the decay schedule anew (a run of its own in the paper)
    alphas: list[float] = field(default_factory=list)  # one stage per value instead of the preset's (Fig. 2's sweep: [0.0] .. [1.0])


@dataclass
class TrainConfig:
    model: ModelConfig = field(default_factory=ModelConfig)
    data: DataConfig = field(default_factory=DataConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    lr: float = 1e-3
    lr_decay: float = 1.0  # the learning rate is multiplied by this after every epoch (the paper gives only the initial 1e-3)
    seed: int = 0
    out: str = "runs/train"
    accelerator: str = "auto"
    devices: str = "auto"
    strategy: str = "auto"
    num_nodes: int = 1
    max_batches_per_epoch: int = 0  # 0 = all
    flownet2_css: str = ""  # a FlowNet2-CSS checkpoint (NVIDIA's, clvo pretrain-flow's) or a CL-VO .ckpt to start CL-VO's cascade from
    flownet_s: str = ""  # a FlowNet2-S checkpoint (clvo pretrain-flow network=s, or NVIDIA's) to start DeepVO's encoder from
    progress: bool = True
    deterministic: str = "warn"  # true | warn | false: torch.use_deterministic_algorithms; warn runs on where CUDA has no deterministic kernel
    precision: str = "32-true"  # Lightning's: 32-true (the paper's float32), 16-mixed, bf16-mixed, bf16-true
    gradient_clip_val: float = 0.0  # clip the gradient norm to this (0 = never, as the paper)
    accumulate_grad_batches: int = 1  # an optimizer step every N batches: N x data.batch_size sub-trajectories a step
    check_val_every_n_epoch: int = 1  # validate after every N-th epoch (the paper: every one); stages and patience still count epochs
    lr_scaling: str = "none"  # none | linear: lr x (processes x accumulate_grad_batches), the global batch over data.batch_size
    frozen_cache_mb: float = 2048.0  # a frozen cascade's features of each distinct pair are kept, up to this many MB (0: computed every step)
    checkpoint_rule: str = "best"  # best.ckpt: best = lowest validation error over all stages | final-stage = within the curriculum's last stage
    audit: bool = False  # each rank writes the sub-trajectories it trained on and a digest of its final weights


def load_config(path: str | None = None, overrides: list[str] | None = None) -> TrainConfig:
    """Defaults < YAML file < ``key=value`` overrides. ``model.size=tiny`` applies that size's
    settings before any explicit ``model.*`` key; ``curriculum=NAME`` selects a preset. An unknown
    key or a value of the wrong type is a ValueError that names it."""
    from omegaconf.errors import OmegaConfBaseException

    if path and not Path(path).is_file():
        raise FileNotFoundError(f"{path}: no such config file")
    try:
        return _load_config(path, overrides)
    except OmegaConfBaseException as exc:
        key = getattr(exc, "full_key", None)
        where = f"config{' ' + str(path) if path else ''}" + (f", key {key}" if key else "")
        raise ValueError(f"{where}: {str(exc).splitlines()[0]}") from None


def _load_config(path, overrides) -> TrainConfig:
    base = OmegaConf.structured(TrainConfig)
    layers = [OmegaConf.load(path)] if path else []
    dotlist = []
    for o in overrides or []:
        if "=" not in o:
            raise ValueError(f"override {o!r} is not key=value")
        k, v = o.split("=", 1)
        if v == "":
            o = f"{k}=''"  # key= means the empty string (flownet2_css= trains the cascade from scratch)
        dotlist.append(f"curriculum.preset={v}" if k == "curriculum" else o)
    layers.append(from_dotlist(dotlist))
    merged = OmegaConf.merge(base, *layers)
    size = merged.model.size
    if size not in SIZES:
        raise ValueError(f"model.size must be one of {sorted(SIZES)}, got {size!r}")
    sized = OmegaConf.merge(base, {"model": SIZES[size]}, *layers)
    cfg: TrainConfig = OmegaConf.to_object(sized)
    cfg.data.train, cfg.data.val, cfg.data.test = (sequence_names(x) for x in (cfg.data.train, cfg.data.val, cfg.data.test))
    d = cfg.data
    seen = sorted(set(d.test) & (set(d.train) | set(d.val)))
    if seen:
        raise ValueError(f"config{' ' + str(path) if path else ''}: test sequences {seen} are also training or validation sequences; "
                         "a test sequence must never choose a model")
    if not 0.0 <= d.val_from_train < 0.5:
        raise ValueError(f"data.val_from_train must be in [0, 0.5), got {d.val_from_train}")
    if not d.val and d.val_from_train == 0:
        raise ValueError("no validation data: give data.val sequences or a data.val_from_train share")
    deterministic_mode(cfg.deterministic)
    if cfg.precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {cfg.precision!r}")
    if cfg.checkpoint_rule not in ("best", "final-stage"):
        raise ValueError(f"checkpoint_rule must be best or final-stage, got {cfg.checkpoint_rule!r}")
    if cfg.lr_scaling not in ("none", "linear"):
        raise ValueError(f"lr_scaling must be none or linear, got {cfg.lr_scaling!r}")
    if cfg.check_val_every_n_epoch < 1:
        raise ValueError(f"check_val_every_n_epoch must be at least 1, got {cfg.check_val_every_n_epoch}")
    if cfg.gradient_clip_val < 0 or cfg.accumulate_grad_batches < 1:
        raise ValueError(f"gradient_clip_val must be >= 0 and accumulate_grad_batches >= 1, got {cfg.gradient_clip_val} and {cfg.accumulate_grad_batches}")
    if cfg.model.height % 64 or cfg.model.width % 64:
        raise ValueError(f"model input {cfg.model.height}x{cfg.model.width}: both sides must be multiples of 64")
    for key, model in (("flownet2_css", "clvo"), ("flownet_s", "deepvo")):
        if getattr(cfg, key) and cfg.model.name != model:
            raise ValueError(f"config{' ' + str(path) if path else ''}: {key} starts {model}'s flow network, but model.name is "
                             f"{cfg.model.name} ({key}= for none)")
    frame_spec(cfg)
    return cfg


def frame_spec(cfg: "TrainConfig") -> FrameSpec:
    """How the run's frames are made (``model.height``, ``model.width``, ``data.grey``, ``data.fit``,
    ``data.fov``, ``data.exposure``)."""
    fov = None if cfg.data.fov is None else tuple(float(f) for f in cfg.data.fov)
    exposure = None if cfg.data.exposure is None else float(cfg.data.exposure)
    return FrameSpec(cfg.model.height, cfg.model.width, grey=cfg.data.grey, fit=cfg.data.fit, fov=fov, fov_to=cfg.data.fov_to,
                     fov_pad=cfg.data.fov_pad, exposure=exposure)


def from_dotlist(dotlist: list[str]):
    """``key=value`` overrides as a config; one whose value is not valid YAML is a ValueError naming it."""
    try:
        return OmegaConf.from_dotlist(dotlist)
    except yaml.YAMLError as exc:
        for o in dotlist:
            try:
                OmegaConf.from_dotlist([o])
            except yaml.YAMLError:
                raise bad_override(o, exc) from None
        raise


def bad_override(override: str, exc: Exception) -> ValueError:
    """The error of a ``key=value`` override whose value YAML cannot read (train and pretrain-flow)."""
    return ValueError(f"override {override!r}: its value is not valid YAML ({getattr(exc, 'problem', exc)}); quote it, or close its brackets")


DETERMINISTIC = {"true": True, "warn": "warn", "false": False}
PRECISIONS = ("32-true", "16-mixed", "bf16-mixed", "bf16-true")


def deterministic_mode(value) -> bool | str:
    """Lightning's ``deterministic`` from a config's ``true``, ``warn`` or ``false``. ``warn`` (the
    default) selects deterministic kernels where there are any and warns, naming the op, where
    there are none (the bilinear upsampling's backward on CUDA, on the fine-tuned cascade's path),
    instead of stopping at the first backward step; on a CPU the three are the same."""
    key = str(value).lower()
    if key not in DETERMINISTIC:
        raise ValueError(f"deterministic must be true, warn or false, got {value!r}")
    return DETERMINISTIC[key]


def sequence_names(names: list) -> list[str]:
    """YAML reads an unquoted 00 as the number 0: sequence names are KITTI's two digits."""
    return [str(n).zfill(2) if str(n).isdigit() else str(n) for n in names]


def save_config(cfg, path: str | Path) -> Path:
    """Any run configuration dataclass as YAML (beside a run's outputs)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    return path
