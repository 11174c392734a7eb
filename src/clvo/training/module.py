"""The LightningModule: a VO model trained with the bounded loss under the curriculum."""

import math
import warnings
from pathlib import Path

import lightning as L
import numpy as np
import torch

from ..curriculum import Curriculum, preset
from ..evaluation.kitti_devkit import has_segments, mean_errors, segment_errors
from ..io.atomic import atomic_torch_save
from ..losses import bounded_pose_loss_terms
from ..models import build_model
from ..models.feature_cache import PairFeatureCache, check_cacheable
from .config import TrainConfig
from .predict import predict_relative, trajectory_from_relative


class NonFiniteLoss(ValueError):
    """A NaN or infinite training loss: the run stops before an optimizer step takes it."""


class VOModule(L.LightningModule):
    def __init__(self, cfg: TrainConfig, normalizer_state: dict | None = None, val_sequences=None):
        super().__init__()
        self.cfg = cfg
        self.model = build_model(cfg.model)
        if cfg.model.freeze_flow and cfg.frozen_cache_mb > 0:
            check_cacheable(self.model.flow_modules())
            self.model.feature_cache = PairFeatureCache(cfg.frozen_cache_mb)
        c = cfg.curriculum
        self.curriculum = Curriculum(preset(c.preset, c.window, c.max_epochs, c.patience, c.alphas), ramp_epochs=c.ramp_epochs)
        self.normalizer_state = normalizer_state
        self.val_sequences = val_sequences or []
        self.monitor = "val/loss"  # what best.ckpt is chosen on (select_monitor)
        self.pending_restore = False  # a stage ended: start the next one at the next epoch's start
        self.restore_weights = False  # ... from the stage-best weights (a stage that ended in its ramp has none)
        self._prefill_over = False  # an epoch brought too few new pairs to prefill the feature cache with

    # -- the loop ---------------------------------------------------------------------------
    def global_batch(self) -> tuple[int, float]:
        """(sub-trajectories an optimizer step takes over all processes, the learning rate used):
        ``data.batch_size`` is per process; ``lr_scaling: linear`` multiplies ``lr`` by the global
        batch over ``data.batch_size`` (Goyal et al.'s rule), ``none`` (the default) keeps it."""
        trainer = getattr(self, "_trainer", None)
        world = trainer.world_size if trainer is not None else 1
        factor = world * self.cfg.accumulate_grad_batches
        return self.cfg.data.batch_size * factor, self.cfg.lr * (factor if self.cfg.lr_scaling == "linear" else 1)

    def on_fit_start(self):
        batch, lr = self.global_batch()
        if self.trainer.is_global_zero and (self.trainer.world_size > 1 or self.cfg.accumulate_grad_batches > 1):
            print(f"global batch {batch} sub-trajectories a step ({self.cfg.data.batch_size} a process x {self.trainer.world_size} processes x "
                  f"{self.cfg.accumulate_grad_batches} accumulated), lr {lr:g} (lr_scaling {self.cfg.lr_scaling})")

    def on_fit_end(self):
        if self.curriculum.finished and self.trainer.is_global_zero:  # no stage is restored again
            for path in Path(self.cfg.out).glob("stage_best*.pt"):  # with the single file of a run begun before one a stage
                path.unlink()

    def configure_optimizers(self):
        opt = torch.optim.Adam([p for p in self.model.parameters() if p.requires_grad], lr=self.global_batch()[1])
        if self.cfg.lr_decay == 1.0:
            return opt
        return {"optimizer": opt, "lr_scheduler": {"scheduler": torch.optim.lr_scheduler.ExponentialLR(opt, self.cfg.lr_decay), "interval": "epoch"}}

    def on_train_batch_start(self, batch, batch_idx):
        # Dropout draws from a generator seeded per (epoch, batch): a resumed run repeats it
        # exactly, whatever else (a DataLoader iterator, say) drew from the global generator.
        torch.manual_seed((self.cfg.seed * 1_000_003 + self.current_epoch) * 100_003 + batch_idx)

    def on_train_epoch_start(self):
        if self.pending_restore:
            self.start_stage()
        loader = self.trainer.train_dataloader
        self.prefill_features(loader)
        if self.cfg.audit:
            import json

            ds, rank = loader.dataset, self.trainer.global_rank
            mine = [ds.draw(epoch)[i] for epoch, i in iter(loader.sampler)]
            path = Path(self.cfg.out) / "audit" / f"rank{rank}_epoch{self.current_epoch}.json"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(mine))

    def prefill_features(self, loader) -> None:
        """A frozen cascade's features of the epoch's pairs, computed before its steps in full chunks
        (``PairFeatureCache.prefill``): the batches this process will train on, drawn and cropped as
        the loader will (its sampler reads the epoch in progress), under the precision the steps
        use. The features are those the steps would compute, so training is the same to the bit;
        once an epoch brings fewer new pairs than a chunk, or the cache is full, it stops."""
        from torch.utils.data import BatchSampler

        cache = self.model.feature_cache
        if cache is None or self._prefill_over or cache.refused:
            return
        batches = BatchSampler(loader.sampler, loader.batch_size, loader.drop_last)
        clips = (loader.collate_fn([loader.dataset[k] for k in keys])[0].to(self.device) for keys in batches)
        with torch.no_grad(), self.trainer.precision_plugin.forward_context():
            new = cache.prefill(self.model.pair_features, clips)
        self._prefill_over = new < cache.chunk

    def on_train_end(self):
        if self.cfg.audit:
            import hashlib

            h = hashlib.sha256()
            for k, v in sorted(self.model.state_dict().items()):
                h.update(k.encode())
                h.update(v.detach().cpu().contiguous().numpy().tobytes())
            path = Path(self.cfg.out) / "audit" / f"rank{self.trainer.global_rank}_weights.sha256"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(h.hexdigest())

    def _loss(self, batch):
        images, targets = batch
        pred = self.model(images)
        return bounded_pose_loss_terms(pred, targets, self.curriculum.alpha, self.curriculum.window, self.cfg.loss.delta, self.cfg.loss.zeta)

    def training_step(self, batch, batch_idx):
        terms = self._loss(batch)
        if not torch.isfinite(terms.total):
            raise NonFiniteLoss(f"training loss is {float(terms.total.detach())} at step {self.global_step} (epoch {self.current_epoch}, batch {batch_idx}); "
                                f"stopped before the weights took it. The last good checkpoint is {self.trainer.default_root_dir}/checkpoints/"
                                "last.ckpt: lower lr, check the data, then resume with --resume")
        self.log_dict({"train/loss": terms.total, "train/rel": terms.rel, "train/com": terms.com}, prog_bar=False, on_epoch=True, on_step=False,
                      batch_size=batch[0].shape[0])
        return terms.total

    def validation_step(self, batch, batch_idx):
        terms = self._loss(batch)
        self.log("val/loss", terms.total, prog_bar=True, on_epoch=True, batch_size=batch[0].shape[0], sync_dist=True)

    def on_validation_epoch_end(self):
        if self.trainer.sanity_checking:
            return
        val_loss = float(self.trainer.callback_metrics["val/loss"])
        # Whole-sequence metrics on one rank only; the others receive them.
        metrics = self.trainer.strategy.broadcast(self.trajectory_metrics() if self.trainer.is_global_zero else None, src=0)
        self.log_dict({"val/t_err_pct": metrics[0], "val/r_err_deg_per_100m": metrics[1],
                       "curriculum/alpha": float(self.curriculum.alpha), "curriculum/window": float(self.curriculum.window),
                       "curriculum/stage": float(self.curriculum.stage), "lr": float(self.optimizers().param_groups[0]["lr"])}, sync_dist=True)
        if self.cfg.checkpoint_rule == "final-stage":
            value = val_loss if self.monitor == "val/loss" else metrics[0]
            final = self.curriculum.stage == len(self.curriculum.stages) - 1
            self.log("val/final_stage", float(value) if final else math.inf, sync_dist=True)
        stage = self.curriculum.stage
        step = self.curriculum.update(val_loss, epochs=self.cfg.check_val_every_n_epoch)
        if self.trainer.is_global_zero and step["improved"]:
            atomic_torch_save(self.model.state_dict(), self.stage_best_path(stage))
        # The weights stay those just validated until the checkpoint callbacks have saved them
        # under this epoch's metrics; the next stage begins at the next epoch's start.
        self.pending_restore = bool(step["restore"] or (step["advance"] and self.cfg.curriculum.fresh_optimizer))
        self.restore_weights = bool(step["restore"])
        if step["finished"]:
            self.trainer.should_stop = True

    def select_monitor(self, monitor: str) -> str:
        """The metric ``best.ckpt`` keeps the lowest of: ``monitor`` itself (``checkpoint_rule:
        best``), or ``val/final_stage``, the same value in the curriculum's last stage and infinite
        before it (``final-stage``: a GA-CL run is then never tested with an alpha = 1 checkpoint)."""
        self.monitor = monitor
        if monitor == "val/loss" and self.cfg.checkpoint_rule == "best" and len({s.alpha for s in self.curriculum.stages}) > 1:
            warnings.warn("best.ckpt is chosen on the validation loss (no validation sequence is long enough for a devkit segment), whose "
                          "scale changes with alpha from stage to stage, so the best over all stages favours the alpha = 1 stage; "
                          "checkpoint_rule=final-stage keeps the last stage's best", stacklevel=2)
        return self.checkpoint_monitor

    def stage_best_path(self, stage: int) -> Path:
        """Curriculum stage ``stage``'s best weights so far: one file a stage, so that a run killed
        after the next stage saved its first best, and resumed from a checkpoint before the switch,
        restores the stage that ended and not the weights saved since."""
        return Path(self.cfg.out) / f"stage_best.{stage}.pt"

    @property
    def checkpoint_monitor(self) -> str:
        """The metric ``best.ckpt``'s callback watches (see :meth:`select_monitor`)."""
        return self.monitor if self.cfg.checkpoint_rule == "best" else "val/final_stage"

    def start_stage(self) -> None:
        """Begin the stage the curriculum moved to: the best weights of the stage just ended, and
        (``curriculum.fresh_optimizer``) a new Adam and learning-rate schedule."""
        self.trainer.strategy.barrier()
        ended = self.curriculum.stage - 1
        if self.restore_weights:
            path, single = self.stage_best_path(ended), Path(self.cfg.out) / "stage_best.pt"  # the file of a run begun before one a stage
            if not path.exists() and single.exists():
                path = single
            self.model.load_state_dict(torch.load(path, map_location=self.device, weights_only=True))
        if self.trainer.is_global_zero:  # no checkpoint from here on restores a stage before the one that ended
            for old in range(ended):
                self.stage_best_path(old).unlink(missing_ok=True)
        if self.cfg.curriculum.fresh_optimizer:
            self.trainer.strategy.setup_optimizers(self.trainer)
        self.pending_restore = False

    def trajectory_metrics(self) -> tuple[float, float]:
        """Pooled devkit t_err (%) and r_err (deg/100 m) of whole validation sequences; those too
        short for a segment are not predicted (they would add none)."""
        from .subtrajectories import Normalizer

        scored = [s for s in self.val_sequences if has_segments(s.poses)]
        if not scored:
            return math.nan, math.nan
        norm = Normalizer.from_state(self.normalizer_state)
        segs = []
        for s in scored:
            est = trajectory_from_relative(predict_relative(self.model, s.frames, norm))
            segs.append(segment_errors(s.poses, est))
        from ..evaluation.kitti_devkit import SegmentErrors

        m = mean_errors(SegmentErrors.concatenate(segs))
        if m is None:
            return math.nan, math.nan
        return m[0] * 100.0, float(np.degrees(m[1]) * 100.0)

    # -- checkpoints ------------------------------------------------------------------------
    def on_save_checkpoint(self, checkpoint):
        from omegaconf import OmegaConf

        checkpoint["clvo"] = {
            "curriculum": self.curriculum.state_dict(),
            "pending_restore": self.pending_restore,
            "restore_weights": self.restore_weights,
            "normalizer": self.normalizer_state,
            "config": OmegaConf.to_container(OmegaConf.structured(self.cfg)),
            "monitor": self.monitored(),
        }

    def monitored(self) -> dict:
        """best.ckpt's monitor and its value at this save, which ``tested_checkpoint`` records (a
        weights-only checkpoint keeps no callback state)."""
        name, trainer = self.checkpoint_monitor, getattr(self, "_trainer", None)
        value = trainer.callback_metrics.get(name) if trainer is not None else None
        return {"name": name, "value": None if value is None else float(value)}

    def on_load_checkpoint(self, checkpoint):
        state = checkpoint["clvo"]
        self.curriculum = Curriculum.from_state(state["curriculum"])
        self.normalizer_state = state["normalizer"]
        self.pending_restore = bool(state.get("pending_restore", False))
        self.restore_weights = bool(state.get("restore_weights", self.pending_restore))
