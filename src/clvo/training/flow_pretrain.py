"""``clvo pretrain-flow``: FlowNet2's stacked training of the cascade on rendered pairs.

Stage C trains FlowNet2-C; stage CS trains the first FlowNet-S on C's flow with C frozen; stage
CSS the second on S1's with C and S1 frozen (Ilg et al. 2017, Sec. 4). Each stage is a run of its
own (fresh Adam, its own schedule) under ``<out>/<stage>/``; a finished stage is skipped when the
command is repeated and an interrupted one resumes from its last checkpoint. The result is
``<out>/FlowNet2-CSS_checkpoint.pth.tar`` in NVIDIA's layout. With ``network: s`` one stage, S,
trains a FlowNet2-S on the stacked pair (DeepVO's encoder) into ``<out>/FlowNet2-S_checkpoint.pth.tar``.
"""

import math
import warnings
from pathlib import Path

import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import ModelCheckpoint
from lightning.pytorch.loggers import CSVLogger
from torch.utils.data import DataLoader, Dataset

from ..losses.multiscale import multiscale_epe_loss
from ..models.checkpoints import load_flownet2, save_flownet2
from ..models.flownet import DIV_FLOW, FlowNet2CSS, FlowNet2S, nvidia_normalize, upsample4
from .config import deterministic_mode
from .flow_config import FlowPretrainConfig, FlowStage, save_flow_config
from .flow_pairs import FlowPairs, FlowPairSet, concat_pairs, load_flow_pairs
from .run import AtomicCheckpointIO
from .sampling import EpochSampler
from .workers import WorkerInit

NETWORKS = {"css": "FlowNet2-CSS", "s": "FlowNet2-S"}  # cfg.network -> the name NVIDIA's checkpoint files carry
CHECKPOINTS = {k: f"{name}_checkpoint.pth.tar" for k, name in NETWORKS.items()}
CHECKPOINT = CHECKPOINTS["css"]


def stage_outputs(net: FlowNet2CSS | FlowNet2S, x: torch.Tensor, stage: str):
    """The multi-scale outputs (flow2..flow6, flow / 20) of the stage's network for normalised
    pairs x (B, 6, H, W); the networks before it run without gradient."""
    if stage == "S":
        return net.outputs(x)
    if stage == "C":
        return net.flownetc(x)
    with torch.no_grad():
        flow = upsample4(net.flownetc(x)[0] * DIV_FLOW)
        if stage == "CSS":
            flow = upsample4(net.flownets_1(net.stage_input(x, flow))[0] * DIV_FLOW)
    head = net.flownets_1 if stage == "CS" else net.flownets_2
    return head(net.stage_input(x, flow))


def stage_network(net: FlowNet2CSS | FlowNet2S, stage: str) -> torch.nn.Module:
    if stage == "S":
        return net
    return {"C": net.flownetc, "CS": net.flownets_1, "CSS": net.flownets_2}[stage]


class _Draws(Dataset):
    """An epoch of ``steps * batch`` samples drawn with replacement from the pairs, from a
    generator seeded by (seed, epoch): keys ``(epoch, i)`` come from an EpochSampler."""

    def __init__(self, pairs: FlowPairs, length: int, seed: int):
        self.pairs, self.length, self.seed = pairs, length, seed
        self._epoch, self._order = None, None

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, key):
        epoch, i = key
        if epoch != self._epoch:
            self._epoch = epoch
            self._order = np.random.default_rng([self.seed, epoch]).integers(0, len(self.pairs), self.length)
        return self.pairs.sample(int(self._order[i]), (self.seed, epoch, i))


class FlowStageModule(L.LightningModule):
    def __init__(self, net: FlowNet2CSS | FlowNet2S, stage: FlowStage):
        super().__init__()
        self.net, self.stage = net, stage
        net.requires_grad_(False)
        stage_network(net, stage.name).requires_grad_(True)

    def training_step(self, batch, batch_idx):
        images, flow, valid = batch
        loss = multiscale_epe_loss(stage_outputs(self.net, nvidia_normalize(images), self.stage.name), flow, valid)
        self.log("train/loss", loss, on_step=True, on_epoch=True, prog_bar=True, batch_size=images.shape[0])
        return loss

    def validation_step(self, batch, batch_idx):
        images, flow, valid = batch
        out = stage_outputs(self.net, nvidia_normalize(images), self.stage.name)
        est = upsample4(out[0] * DIV_FLOW, "nearest" if self.stage.name == "CSS" else "bilinear")
        err = torch.linalg.vector_norm(est - flow, dim=1)
        epe = (err * valid).sum() / valid.sum().clamp_min(1)
        self.log("val/epe", epe, on_epoch=True, prog_bar=True, batch_size=images.shape[0], sync_dist=True)

    def configure_optimizers(self):
        params = [p for p in stage_network(self.net, self.stage.name).parameters()]
        opt = torch.optim.Adam(params, lr=self.stage.lr)
        milestones = [int(f * self.stage.steps) for f in self.stage.halve_at]
        sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones, 0.5)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}


def build_net(cfg: FlowPretrainConfig) -> FlowNet2CSS | FlowNet2S:
    torch.manual_seed(cfg.seed)
    geo = cfg.geometry()
    return FlowNet2S(geo["width"]) if cfg.network == "s" else FlowNet2CSS(**geo)


def _pairs(cfg: FlowPretrainConfig, which: str) -> FlowPairSet:
    h, w = cfg.input_size()
    sets = [load_flow_pairs(s.root, getattr(s, which), h, w, cfg.cache_dir, cfg.progress) for s in cfg.sets if getattr(s, which)]
    if not sets:
        raise ValueError(f"no {which} sequences in the config's sets")
    return concat_pairs(sets)


def _subset(p: FlowPairSet, n: int) -> FlowPairSet:
    """``n`` pairs spread evenly over the set (deterministic)."""
    idx = np.linspace(0, len(p) - 1, min(n, len(p))).round().astype(int)
    return FlowPairSet(p.images[idx], p.flow[idx], p.valid[idx], [p.index[i] for i in idx])


def _val_loader(val: FlowPairSet, batch: int) -> DataLoader:
    return DataLoader(FlowPairs(val), batch_size=batch, shuffle=False)


def pretrain(cfg: FlowPretrainConfig) -> Path:
    """Run (or continue) every stage; returns the final checkpoint's path."""
    warnings.filterwarnings("ignore", message=r"`isinstance\(treespec, LeafSpec\)` is deprecated")
    out, checkpoint = Path(cfg.out), CHECKPOINTS[cfg.network]
    net = build_net(cfg)
    if cfg.init:
        start = load_flownet2(cfg.init)
        shapes = lambda m: {k: tuple(v.shape) for k, v in m.state_dict().items()}
        if shapes(start) != shapes(net):
            raise ValueError(f"init={cfg.init}: not a {NETWORKS[cfg.network]} of size={cfg.size} (its layers differ from the configured "
                             "network's)")
        net = start
    save_flow_config(cfg, out / "config.yaml")
    train, val = _pairs(cfg, "train"), _subset(_pairs(cfg, "val"), cfg.val_pairs)
    for k, stage in enumerate(cfg.stages):
        d = out / stage.name
        done = d / checkpoint
        if done.exists():
            net = load_flownet2(done)
            continue
        if k > 0:
            net = load_flownet2(out / cfg.stages[k - 1].name / checkpoint)
        net.train()
        _train_stage(cfg, stage, net, train, val, d)
        save_flownet2(net, done, epoch=k + 1, best_epe=_last_val_epe(d), meta={"stage": stage.name})
    final = out / checkpoint
    save_flownet2(net, final, epoch=len(cfg.stages), best_epe=_last_val_epe(out / cfg.stages[-1].name), half=cfg.half,
                  meta={"stages": [s.name for s in cfg.stages], "seed": cfg.seed, "input_size": list(cfg.input_size())})
    return final


def _train_stage(cfg: FlowPretrainConfig, stage: FlowStage, net: FlowNet2CSS | FlowNet2S, train: FlowPairSet, val: FlowPairSet, d: Path) -> None:
    L.seed_everything(cfg.seed, workers=True, verbose=False)
    steps_per_epoch = min(cfg.val_every, stage.steps)
    draws = _Draws(FlowPairs(train, cfg.augment), steps_per_epoch * cfg.batch_size, cfg.seed * 7919 + len(stage.name))
    loader = DataLoader(draws, batch_size=cfg.batch_size, sampler=EpochSampler(len(draws)), num_workers=cfg.num_workers,
                        persistent_workers=cfg.num_workers > 0, worker_init_fn=WorkerInit())
    module = FlowStageModule(net, stage)
    last = d / "checkpoints" / "last.ckpt"
    trainer = L.Trainer(
        default_root_dir=str(d), max_steps=stage.steps, max_epochs=math.ceil(stage.steps / steps_per_epoch),
        accelerator=cfg.accelerator, devices=cfg.devices if cfg.devices == "auto" else int(cfg.devices),
        callbacks=[ModelCheckpoint(dirpath=d / "checkpoints", filename="last", monitor=None, save_top_k=1, enable_version_counter=False)],
        logger=CSVLogger(str(d), name="csv", version=""), plugins=[AtomicCheckpointIO()], enable_progress_bar=cfg.progress,
        num_sanity_val_steps=0, deterministic=deterministic_mode(cfg.deterministic), log_every_n_steps=max(1, min(10, steps_per_epoch)),
        enable_model_summary=False,
        use_distributed_sampler=False,
    )
    loader.sampler.epoch_source = lambda: trainer.fit_loop.epoch_progress.current.processed
    trainer.fit(module, loader, _val_loader(val, cfg.batch_size), ckpt_path=str(last) if last.exists() else None)


def _last_val_epe(d: Path) -> float:
    import csv

    path = d / "csv" / "metrics.csv"
    if not path.exists():
        return float("nan")
    rows = [r for r in csv.DictReader(path.open()) if r.get("val/epe")]
    return float(rows[-1]["val/epe"]) if rows else float("nan")
