"""``clvo train``: data, module, trainer, resume. Lightning does the loop, checkpointing,
logging, progress bars and DDP (``strategy=ddp devices=N``, or several processes from ``torchrun``)."""

import json
import os
import warnings
from contextlib import contextmanager
from pathlib import Path

import lightning as L
from lightning.pytorch.callbacks import ModelCheckpoint
from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger
from lightning.pytorch.plugins.io import TorchCheckpointIO
from torch.utils.data import DataLoader

from ..io.atomic import atomic_torch_save, remove_stale_temporaries
from .checkpoint import safe_load
from .config import TrainConfig, deterministic_mode, frame_spec, save_config
from .data import fit_normalizer, frame_record, load_sequences, split_tails
from .logs import keep_earlier_log
from .module import VOModule
from .sampling import EpochSampler
from .subtrajectories import SubTrajectories, Windows, crop_collate
from .workers import WorkerInit


class AtomicCheckpointIO(TorchCheckpointIO):
    """Write to a temporary file, then rename: a kill never leaves a half-written checkpoint."""

    def save_checkpoint(self, checkpoint, path, storage_options=None):
        atomic_torch_save(checkpoint, path)


def build(cfg: TrainConfig):
    for key, made_by in (("flownet2_css", "configs/flownet2_tiny_synth.yaml"), ("flownet_s", "configs/flownets_tiny_synth.yaml")):
        if getattr(cfg, key) and not Path(getattr(cfg, key)).is_file():  # said before the frames are read
            raise FileNotFoundError(f"{key}={getattr(cfg, key)}: no such file (NVIDIA's, or clvo pretrain-flow's: its config {made_by} says how "
                                    f"the tiny one is made)")
    d, spec = cfg.data, frame_spec(cfg)
    train = load_sequences(d.root, d.train, spec, d.camera, d.cache_dir, cfg.progress)
    train, tails = split_tails(train, d.val_from_train)
    val = load_sequences(d.root, d.val, spec, d.camera, d.cache_dir, cfg.progress) + tails
    normalizer = fit_normalizer(train, d.normalize_std)
    train_ds = SubTrajectories(train, normalizer, d.per_sequence, d.min_len, d.max_len, cfg.seed, d.augment)
    val_ds = Windows(val, normalizer, d.val_len)
    module = VOModule(cfg, normalizer.state(), val)
    if cfg.flownet2_css:
        from ..models import copy_flownet2css_into_clvo

        copy_flownet2css_into_clvo(module.model, cfg.flownet2_css)
    if cfg.flownet_s:
        from ..models import copy_flownets_into_deepvo

        copy_flownets_into_deepvo(module.model, cfg.flownet_s)
    loaders = (
        DataLoader(train_ds, batch_size=d.batch_size, sampler=EpochSampler(len(train_ds)), num_workers=d.num_workers, collate_fn=crop_collate,
                   persistent_workers=d.num_workers > 0, worker_init_fn=WorkerInit()),
        DataLoader(val_ds, batch_size=d.batch_size, shuffle=False, num_workers=d.num_workers, collate_fn=crop_collate,
                   persistent_workers=d.num_workers > 0, worker_init_fn=WorkerInit()),
    )
    return module, loaders


def best_monitor(val_sequences) -> str:
    """``best.ckpt`` keeps the lowest validation t_err: the curriculum's losses change scale with
    alpha, so they do not compare across stages. Validation sequences shorter than the devkit's
    shortest segment (100 m) have no t_err; then the validation loss decides."""
    from ..evaluation.kitti_devkit import has_segments

    return "val/t_err_pct" if any(has_segments(s.poses) for s in val_sequences) else "val/loss"


def train(cfg: TrainConfig, resume: bool = False, callbacks: list | None = None) -> Path:
    """Train; returns the run folder. ``resume`` continues from ``<out>/checkpoints/last.ckpt``;
    ``callbacks`` are extra Lightning callbacks (they run before the checkpoint callbacks)."""
    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"out={out} is a file; give a folder for the run")
    ckpt_dir = out / "checkpoints"
    last = ckpt_dir / "last.ckpt"
    if resume and not last.exists():
        raise FileNotFoundError(f"{last}: nothing to resume")
    if not resume and last.exists():
        raise FileExistsError(f"{out} already holds a run; pass --resume to continue it or choose another out=")
    if resume:
        safe_load(last)  # a truncated or foreign last.ckpt is named here, not deep inside Lightning
    # Lightning's own use of a torch API that torch 2.13 deprecates; nothing a user can act on.
    warnings.filterwarnings("ignore", message=r"`isinstance\(treespec, LeafSpec\)` is deprecated")
    L.seed_everything(cfg.seed, workers=True, verbose=False)
    built = build(cfg)  # every input is read (and refused if bad) before the run folder is touched
    out.mkdir(parents=True, exist_ok=True)
    with training_lock(out):
        if not resume and last.exists():
            raise FileExistsError(f"{out} already holds a run; pass --resume to continue it or choose another out=")
        return _train(cfg, out, resume, callbacks, built)


def first_process() -> bool:
    """Whether this process is the first of its run, the one that owns the run folder: rank 0 under
    ``torchrun`` (``RANK``), under Lightning's own launcher (which starts the others with
    ``LOCAL_RANK`` and ``NODE_RANK``) or under SLURM, or the only process."""
    env = os.environ
    if "RANK" in env:
        return env["RANK"] == "0"
    if "LOCAL_RANK" in env or "NODE_RANK" in env:
        return env.get("LOCAL_RANK", "0") == "0" and env.get("NODE_RANK", "0") == "0"
    return env.get("SLURM_PROCID", "0") == "0"


@contextmanager
def training_lock(out: Path):
    """One training run per folder: a second one started on it is refused (the lock goes with the
    process, however it ends). The other processes of one DDP run work under the first one's lock."""
    from ..io.locks import pid_lock

    if not first_process():
        yield
        return
    with pid_lock(out / "train.lock", lambda pid: FileExistsError(f"{out}: another process (pid {pid}) is training into this folder; "
                                                                  "wait for it or stop it, or choose another out=")):
        yield


def _train(cfg: TrainConfig, out: Path, resume: bool, callbacks, built) -> Path:
    ckpt_dir = out / "checkpoints"
    last = ckpt_dir / "last.ckpt"
    first = first_process()  # the folder's files are the first process's to clean, move and write
    if first:
        remove_stale_temporaries(ckpt_dir)
        remove_stale_temporaries(out)
    if resume:
        if first:
            keep_earlier_log(out / "csv")
        warnings.filterwarnings("ignore", message=r"Experiment logs directory .* exists and is not empty")  # the earlier log is kept aside
        warnings.filterwarnings("ignore", message=r"Checkpoint directory .* exists and is not empty")  # resuming writes into it
    module, (train_dl, val_dl) = built
    if first:
        save_config(cfg, out / "config.yaml")
        d = cfg.data
        record = frame_record(d.root, list(dict.fromkeys(d.train + d.val)), frame_spec(cfg), d.camera)
        (out / "frames.json").write_text(json.dumps(record, indent=1) + "\n")
    every = cfg.check_val_every_n_epoch
    total_epochs = sum(-(-s.max_epochs // every) * every for s in module.curriculum.stages)  # a stage ends at a validation
    callbacks = list(callbacks or []) + [
        # best.ckpt is for testing, never resumed from: weights and clvo's record without Adam's moments
        # (a third of last.ckpt: 0.95 GB against 2.8 at full size)
        ModelCheckpoint(dirpath=ckpt_dir, filename="best", monitor=module.select_monitor(best_monitor(module.val_sequences)), mode="min", save_top_k=1,
                        enable_version_counter=False, save_weights_only=True),
        ModelCheckpoint(dirpath=ckpt_dir, filename="last", monitor=None, save_top_k=1, enable_version_counter=False),
    ]
    trainer = L.Trainer(
        default_root_dir=str(out),
        max_epochs=total_epochs,
        accelerator=cfg.accelerator,
        devices=cfg.devices if cfg.devices == "auto" else int(cfg.devices),
        strategy=cfg.strategy,
        num_nodes=cfg.num_nodes,
        callbacks=callbacks,
        logger=[TensorBoardLogger(str(out), name="tb", version=""), CSVLogger(str(out), name="csv", version="")],
        plugins=[AtomicCheckpointIO()],
        enable_progress_bar=cfg.progress,
        limit_train_batches=cfg.max_batches_per_epoch or 1.0,
        num_sanity_val_steps=0,
        deterministic=deterministic_mode(cfg.deterministic),
        precision=cfg.precision,
        gradient_clip_val=cfg.gradient_clip_val or None,
        accumulate_grad_batches=cfg.accumulate_grad_batches,
        check_val_every_n_epoch=every,
        log_every_n_steps=1,
        enable_model_summary=False,
        use_distributed_sampler=False,  # EpochSampler splits the ranks and carries the epoch to the workers
    )
    train_dl.sampler.epoch_source = lambda: trainer.fit_loop.epoch_progress.current.processed
    trainer.fit(module, train_dl, val_dl, ckpt_path=str(last) if resume else None, weights_only=True)
    return out
