"""Training end to end on a small synthetic set: exact resume after a kill, DDP on two CPU
processes, and learning beyond trivial predictors."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from clvo.synth import SynthConfig, generate_dataset

from . import forked

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("train_data")
    generate_dataset(d / "root", SynthConfig(sequences=["00", "01", "02"], frames=[60, 60, 40], height=64, width=192, seed=3), progress=False)
    return d


def overrides(data, out, **extra):
    base = {
        "model.name": "deepvo", "model.size": "tiny", "data.root": str(data / "root"), "data.train": "[00,01]", "data.val": "[02]",
        "data.per_sequence": 4, "data.batch_size": 2, "data.min_len": 3, "data.max_len": 5, "data.val_len": 10,
        "data.cache_dir": str(data / "cache"), "curriculum.max_epochs": 1, "curriculum.patience": 5, "out": str(out),
        "progress": "false", "accelerator": "cpu", "devices": "1",
    }
    base.update(extra)
    return [f"{k}={v}" for k, v in base.items()]


def clvo(args, log: Path, new_session: bool = False) -> forked.Run:
    """``clvo args`` in a process of its own (forked from one that has imported clvo and Lightning)."""
    from clvo.cli.main import main

    return forked.start(main, args, log, new_session=new_session)


def final_state(out: Path) -> dict:
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)
    return ckpt


@pytest.mark.slow(30)
def test_kill_then_resume_equals_an_uninterrupted_run(data, tmp_path):
    # 3 stages x 2 epochs: stage switches restore best weights; the learning rate decays and the
    # samples are augmented, so the scheduler's and the sampler's states must resume too.
    # Two DataLoader workers: the epoch must reach them through the sampler, not a stale dataset.
    ov = {"curriculum.max_epochs": 2, "lr_decay": 0.8, "data.augment.strides": "[1,2]", "data.augment.mirror": 0.5,
          "data.num_workers": 2}
    a = clvo(["train", *overrides(data, tmp_path / "a", **ov)], tmp_path / "a.log")
    out_a = a.communicate(timeout=600)
    assert a.returncode == 0, out_a
    b = clvo(["train", *overrides(data, tmp_path / "b", **ov)], tmp_path / "b.log", new_session=True)
    last = tmp_path / "b" / "checkpoints" / "last.ckpt"
    t0 = time.time()
    while not last.exists() and b.poll() is None and time.time() - t0 < 600:
        time.sleep(0.02)
    # the whole process group, as a machine going down would: a DataLoader worker forked in the
    # instant of a kill of its parent alone takes the orphaned state for its own (torch's watchdog
    # compares with the parent it found at start) and lives on
    os.killpg(b.pid, signal.SIGKILL)
    b.communicate(timeout=60)
    killed_epoch = final_state(tmp_path / "b")["epoch"]
    assert killed_epoch < 5, "the kill came too late to interrupt training"
    assert not list((tmp_path / "b" / "checkpoints").glob("*.tmp"))
    r = clvo(["train", "--resume", *overrides(data, tmp_path / "b", **ov)], tmp_path / "resumed.log")
    out_r = r.communicate(timeout=600)
    assert r.returncode == 0, out_r
    summary = lambda out: [line for line in out.splitlines() if line.startswith(("stage ", "best "))]
    assert [line.split(", alpha")[0] for line in summary(out_a)[:3]] == ["stage 1: epochs 0-1", "stage 2: epochs 2-3", "stage 3: epochs 4-5"]
    assert summary(out_a)[-1].startswith("best val/loss")  # the validation sequence is too short for a devkit segment
    assert summary(out_r) == summary(out_a)  # the resumed run's summary reads the log kept from before the kill too
    assert "GPU available" not in out_a and "Tip" not in out_a  # Lightning's start-up lines stay quiet
    sa, sb = final_state(tmp_path / "a"), final_state(tmp_path / "b")
    assert sa["epoch"] == sb["epoch"] == 5
    assert sa["clvo"]["curriculum"] == sb["clvo"]["curriculum"]
    for k, v in sa["state_dict"].items():
        assert torch.equal(v, sb["state_dict"][k]), k


def test_dataloader_workers_start_once_and_train_the_weights_of_none(data, tmp_path, monkeypatch):
    """Two workers train the weights no workers train (augmented draws reach them through the
    sampler) and start once per loader, not once per epoch: a worker that imports torch anew (a
    spawn or forkserver start method) would otherwise pay that import every epoch."""
    from torch.utils.data import dataloader

    from clvo.training.config import load_config
    from clvo.training.run import train

    started = []
    init = dataloader._MultiProcessingDataLoaderIter.__init__
    monkeypatch.setattr(dataloader._MultiProcessingDataLoaderIter, "__init__", lambda self, *a, **k: started.append(1) or init(self, *a, **k))
    ov = {"curriculum.max_epochs": 2, "data.augment.strides": "[1,2]", "data.augment.mirror": 0.5}
    weights = []
    for w in (0, 2):
        out = train(load_config(None, overrides(data, tmp_path / f"w{w}", **ov, **{"data.num_workers": w})))
        weights.append(final_state(out)["state_dict"])
    assert final_state(out)["epoch"] == 5
    assert len(started) == 2  # the training and the validation loader, over six epochs and three stages
    for k, v in weights[0].items():
        assert torch.equal(v, weights[1][k]), k


def _digest(model) -> str:
    import hashlib

    h = hashlib.sha256()
    for k, v in sorted(model.state_dict().items()):
        h.update(k.encode())
        h.update(v.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


@pytest.mark.parametrize("preset, rule, warns", [("ga-cl", "best", True), ("ga-cl", "final-stage", False), ("relative", "best", False)])
def test_choosing_best_ckpt_on_the_loss_across_alphas_warns(tmp_path, preset, rule, warns):
    """The validation loss's scale moves with alpha, so "the lowest loss over all stages" favours
    alpha = 1: a run that chooses so is told; one choosing within the final stage, or whose stages
    share one alpha, is not."""
    import warnings

    from clvo.training.config import load_config
    from clvo.training.module import VOModule

    cfg = load_config(None, ["model.name=deepvo", "model.size=tiny", f"curriculum.preset={preset}", f"checkpoint_rule={rule}", f"out={tmp_path}"])
    module = VOModule(cfg)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        monitor = module.select_monitor("val/loss")
    assert monitor == ("val/loss" if rule == "best" else "val/final_stage")
    assert any("favours the alpha = 1 stage" in str(w.message) for w in seen) == warns


def test_stage_switches_restore_stage_best_with_a_fresh_optimizer_and_checkpoints_hold_the_validated_weights(data, tmp_path):
    """Patience 1: every stage ends at its first epoch without improvement, so each switch must
    bring back weights other than the last validated ones. At the first step of a new stage:
    alpha is the stage's, the weights are the stage's best (lowest validation loss), Adam has no
    moments and the learning rate is the configured one. Every checkpoint holds the weights whose
    metrics it was saved under (the swap used to happen before the checkpoint callbacks saved)."""
    from lightning.pytorch.callbacks import Callback

    from clvo.training.config import load_config
    from clvo.training.run import train

    class Probe(Callback):
        def __init__(self):
            self.epochs, self.starts, self._seen = [], [], -1

        def on_validation_epoch_end(self, trainer, module):  # before the module's hook
            self.validated = (_digest(module.model), module.curriculum.stage)

        def on_validation_end(self, trainer, module):  # after the module's hook, before ModelCheckpoint saves
            m = trainer.callback_metrics
            self.epochs.append({"digest": self.validated[0], "stage": self.validated[1], "saved": _digest(module.model),
                                "val_loss": float(m["val/loss"]), "monitored": {k: float(v) for k, v in m.items() if k.startswith("val/")}})

        def on_train_batch_start(self, trainer, module, batch, batch_idx):
            if trainer.current_epoch != self._seen:
                self._seen = trainer.current_epoch
                opt = trainer.optimizers[0]
                self.starts.append({"epoch": trainer.current_epoch, "stage": module.curriculum.stage, "alpha": module.curriculum.alpha,
                                    "digest": _digest(module.model), "adam_state": len(opt.state), "lr": opt.param_groups[0]["lr"]})

    out = tmp_path / "switch"
    cfg = load_config(None, overrides(data, out, **{"curriculum.max_epochs": 3, "curriculum.patience": 1, "lr_decay": 0.5}))
    probe = Probe()
    train(cfg, callbacks=[probe])
    for e in probe.epochs:
        assert e["saved"] == e["digest"], "a checkpoint was saved with other weights than those its metrics belong to"
    switches = [s for prev, s in zip(probe.starts, probe.starts[1:]) if s["stage"] != prev["stage"]]
    assert [s["alpha"] for s in switches] == [0.5, 0.1]
    restored_other = 0
    for s in switches:
        ended = [e for e in probe.epochs if e["stage"] == s["stage"] - 1]
        best = min(ended, key=lambda e: e["val_loss"])
        assert s["digest"] == best["digest"], "the new stage did not start from the stage-best weights"
        restored_other += s["digest"] != ended[-1]["digest"]
        assert s["adam_state"] == 0 and s["lr"] == pytest.approx(cfg.lr)
    assert restored_other >= 1, "no switch brought back older weights: the test lost its teeth"
    best_ckpt = torch.load(out / "checkpoints" / "best.ckpt", map_location="cpu", weights_only=False)
    from clvo.training.checkpoint import load_trained

    model, _, _ = load_trained(out / "checkpoints" / "best.ckpt")
    owner = [e for e in probe.epochs if e["digest"] == _digest(model)]
    assert owner, "best.ckpt holds weights no epoch validated"
    assert "optimizer_states" not in best_ckpt and "optimizer_states" in torch.load(out / "checkpoints" / "last.ckpt", weights_only=False)
    saved = best_ckpt["clvo"]["monitor"]  # weights only: the monitor's value is clvo's record, not a callback's state
    assert saved["value"] == pytest.approx(owner[-1]["monitored"][saved["name"]], rel=1e-6)


@pytest.mark.slow(15)
@pytest.mark.parametrize("launcher", ["torchrun", "lightning"])
def test_ddp_two_cpu_processes_disjoint_data_identical_weights(data, tmp_path, launcher):
    """Two processes started by ``torchrun`` or by Lightning itself (``clvo train strategy=ddp
    devices=2``, which starts the second process inside the first one's run-folder lock)."""
    out = tmp_path / "ddp"
    ov = overrides(data, out, strategy="ddp", devices="2", audit="true", **{"curriculum.max_epochs": 1, "data.per_sequence": 6})
    env = dict(os.environ, OMP_NUM_THREADS="1")
    for k in ("RANK", "LOCAL_RANK", "NODE_RANK", "SLURM_PROCID", "WORLD_SIZE"):
        env.pop(k, None)
    start = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc-per-node", "2"] if launcher == "torchrun" else [sys.executable]
    p = subprocess.run([*start, "-m", "clvo.cli.main", "train", *ov], cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert p.stdout.count("run written to") == 1 and "best val/loss" in p.stdout, p.stdout[-3000:]  # the summary once
    audit = out / "audit"
    for epoch in range(3):
        r0 = {tuple(s) for s in json.loads((audit / f"rank0_epoch{epoch}.json").read_text())}
        r1 = {tuple(s) for s in json.loads((audit / f"rank1_epoch{epoch}.json").read_text())}
        assert r0 and r1 and not (r0 & r1), f"epoch {epoch}: ranks share samples"
    assert (audit / "rank0_weights.sha256").read_text() == (audit / "rank1_weights.sha256").read_text()


@pytest.mark.parametrize("env, first", [({}, True), ({"RANK": "0"}, True), ({"RANK": "1", "LOCAL_RANK": "0"}, False),
                                        ({"LOCAL_RANK": "1", "NODE_RANK": "0"}, False), ({"LOCAL_RANK": "0", "NODE_RANK": "1"}, False),
                                        ({"LOCAL_RANK": "0", "NODE_RANK": "0", "SLURM_PROCID": "3"}, True), ({"SLURM_PROCID": "2"}, False)])
def test_only_the_first_process_of_a_run_owns_its_folder(monkeypatch, env, first):
    from clvo.training.run import first_process

    for k in ("RANK", "LOCAL_RANK", "NODE_RANK", "SLURM_PROCID"):
        monkeypatch.delenv(k, raising=False)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert first_process() is first


def test_train_refuses_to_overwrite_and_resume_needs_a_run(data, tmp_path):
    from clvo.cli.main import main

    assert main(["train", "--resume", *overrides(data, tmp_path / "none")]) == 2


def test_best_checkpoint_follows_t_err_where_validation_has_devkit_segments():
    from clvo.training.run import best_monitor

    assert best_monitor([straight_sequence(50, 1.0)]) == "val/loss"  # 49 m: no 100 m segment, no t_err
    assert best_monitor([straight_sequence(50, 1.0), straight_sequence(120, 1.0)]) == "val/t_err_pct"


def straight_sequence(n: int, step: float):
    from clvo.training.subtrajectories import SequenceData

    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, 2, 3] = np.arange(n) * step
    return SequenceData(f"{n}x{step}", np.zeros((n, 1, 1, 3), np.uint8), np.zeros((n - 1, 6), np.float32), poses)


def test_has_segments_agrees_with_the_devkits_segments_around_the_shortest_length():
    from clvo.evaluation.kitti_devkit import has_segments, segment_errors

    for n, step in [(100, 1.0), (101, 1.0), (102, 1.0), (11, 10.0), (12, 10.0), (1001, 0.1), (1002, 0.1), (1003, 0.1), (2, 150.0), (1, 1.0)]:
        poses = straight_sequence(n, step).poses
        assert has_segments(poses) == (len(segment_errors(poses, poses)) > 0), (n, step)
    assert not has_segments(straight_sequence(101, 1.0).poses) and has_segments(straight_sequence(102, 1.0).poses)  # 100 m is not past 100


def test_validation_predicts_only_the_sequences_that_have_devkit_segments(tmp_path, monkeypatch):
    """Whole-sequence validation metrics skip a sequence too short for a segment (it adds none)
    without predicting it: the full-size plan's validation tails cost a full-size forward each."""
    import math

    from clvo.training import module as module_mod
    from clvo.training.config import load_config

    calls = []

    def zero_motion(model, frames, norm):
        calls.append(len(frames))
        return np.zeros((len(frames) - 1, 6))

    monkeypatch.setattr(module_mod, "predict_relative", zero_motion)
    m = module_mod.VOModule(load_config(None, ["model.name=deepvo", "model.size=tiny", f"out={tmp_path}"]),
                            normalizer_state={"mean": [0.0, 0.0, 0.0], "std": None},
                            val_sequences=[straight_sequence(50, 1.0), straight_sequence(130, 1.0)])
    t_err, _ = m.trajectory_metrics()
    # standing still: each segment's error is its path, 101 m (the first frame past 100 m) over 100
    assert calls == [130] and t_err == pytest.approx(101.0, rel=1e-6)
    m.val_sequences = [straight_sequence(50, 1.0)]
    assert all(math.isnan(v) for v in m.trajectory_metrics()) and calls == [130]


def devkit_t_err(gt_list, est_list):
    from clvo.evaluation.kitti_devkit import SegmentErrors, mean_errors, segment_errors

    return mean_errors(SegmentErrors.concatenate([segment_errors(g, e) for g, e in zip(gt_list, est_list)]))[0] * 100


@pytest.mark.slow(220)
def test_short_training_on_demo_data_beats_zero_and_mean_motion(tmp_path):
    """``clvo synth --preset demo``, then the demo plan's CL-VO row as one ``clvo train`` (tiny
    CL-VO, its cascade the committed flow prior, frozen; 3 epochs a GA-CL stage of 320
    sub-trajectories) and ``clvo eval`` of ``best.ckpt`` (chosen on the validation streets 04 and
    05) on the test streets 06 and 07, which nothing was chosen on: t_err and the frame-to-frame
    translation error are clearly below those of predicting no motion and of predicting the
    training set's mean motion.

    The margins come from seeds 0-3 on one machine of this kind (AMD EPYC, AVX2, 158 GFLOP/s):
    t_err 11.6, 9.1, 12.8 and 16.2 % (0.40-0.72 of mean motion's 22.5, 0.09-0.16 of zero motion's
    98.9), frame RMSE 0.134, 0.123, 0.128 and 0.138 m (0.31-0.35 of mean motion's 0.394 m, under
    0.15 of zero motion's 0.937). t_err, which compounds heading errors, spreads over seeds much
    more than the frame error does, so its bound is the looser. Tiny DeepVO, which this test trained
    before, moved between machines with the same seed (11.1 % on one, 19.4 on another, with mean
    motion at 22.5): without the flow prior a short training is not far enough past mean motion
    for a bound that holds everywhere, and it took 12.6 min here against about 5 for this run."""
    from clvo.cli.main import main
    from clvo.evaluation import frame_pairs, rpe
    from clvo.io import read_kitti_poses
    from clvo.recordings.readers.kitti import find_sequence
    from clvo.training.predict import trajectory_from_relative
    from clvo.training.subtrajectories import relative_targets

    root, out, ev = tmp_path / "synth-demo", tmp_path / "run", tmp_path / "eval"
    assert main(["synth", "--preset", "demo", "--out", str(root), "--workers", "2", "--no-progress"]) == 0
    ov = [f"data.root={root}", f"out={out}", f"data.cache_dir={tmp_path / 'cache'}", "progress=false", "accelerator=cpu", "devices=1",
          "model.freeze_flow=true", "curriculum.max_epochs=3", "data.per_sequence=80"]
    assert main(["train", "--config", str(ROOT / "configs" / "clvo_demo.yaml"), *ov]) == 0
    assert main(["eval", "--checkpoint", str(out / "checkpoints" / "best.ckpt"), "--data", str(root), "--sequences", "06", "07", "--out", str(ev),
                 "--cache-dir", str(tmp_path / "cache"), "--no-plots"]) == 0
    names = ["06", "07"]
    gt = [find_sequence(root, n).poses for n in names]
    est = [read_kitti_poses(ev / f"{n}.txt").poses for n in names]
    mean = np.concatenate([relative_targets(find_sequence(root, n).poses) for n in ["00", "01", "02", "03"]]).mean(0)
    zero = [trajectory_from_relative(np.zeros((len(g) - 1, 6))) for g in gt]
    mean_traj = [trajectory_from_relative(np.tile(mean, (len(g) - 1, 1))) for g in gt]
    learned, by_zero, by_mean = devkit_t_err(gt, est), devkit_t_err(gt, zero), devkit_t_err(gt, mean_traj)
    assert learned < 0.9 * by_mean and learned < 0.25 * by_zero, (learned, by_mean, by_zero)
    m = json.loads((ev / "metrics.json").read_text())
    assert m["pooled"]["t_err_pct"] == pytest.approx(learned, rel=1e-6)

    def frame_rmse(trajs):
        return np.mean([rpe(g, e, frame_pairs(len(g), 1)).trans_rmse for g, e in zip(gt, trajs)])

    assert frame_rmse(est) < 0.5 * frame_rmse(mean_traj) and frame_rmse(est) < 0.2 * frame_rmse(zero), (frame_rmse(est), frame_rmse(mean_traj))


@pytest.mark.parametrize("mode, enabled, warn_only", [("warn", True, True), ("true", True, False), ("false", False, False)])
def test_deterministic_setting_reaches_torch(data, tmp_path, mode, enabled, warn_only):
    """``deterministic`` as the config says, seen from inside training: ``warn`` (the default)
    keeps deterministic kernels and only warns where CUDA has none, so a GPU run of the fine-tuned
    cascade (bilinear upsampling's backward) goes on instead of stopping at its first backward."""
    from lightning.pytorch.callbacks import Callback

    from clvo.training.config import load_config
    from clvo.training.run import train

    seen = {}

    class Probe(Callback):
        def on_train_start(self, trainer, module):
            seen["flags"] = (torch.are_deterministic_algorithms_enabled(), torch.is_deterministic_algorithms_warn_only_enabled())

    before = (torch.are_deterministic_algorithms_enabled(), torch.is_deterministic_algorithms_warn_only_enabled())
    try:
        cfg = load_config(None, overrides(data, tmp_path / "r", **{"deterministic": mode, "max_batches_per_epoch": 1, "curriculum.max_epochs": 1}))
        assert load_config(None, overrides(data, tmp_path / "d")).deterministic == "warn"
        train(cfg, callbacks=[Probe()])
    finally:
        torch.use_deterministic_algorithms(before[0], warn_only=before[1])
    assert seen["flags"] == (enabled, warn_only)


def test_precision_clipping_and_accumulation_reach_the_trainer(data, tmp_path, capsys):
    """The GPU user's knobs from the config: bf16 autocast inside the training step, the gradient
    norm clipped, one optimizer step per two batches (4 batches, 2 steps), and with
    ``lr_scaling: linear`` the learning rate scaled by the global batch over the per-process one."""
    from lightning.pytorch.callbacks import Callback

    from clvo.training.config import load_config
    from clvo.training.run import train

    seen = {"dtypes": set()}

    class Probe(Callback):
        def on_train_start(self, trainer, module):
            seen["lr"] = trainer.optimizers[0].param_groups[0]["lr"]
            module.model.regressor.fc.register_forward_hook(lambda m, i, o: seen["dtypes"].add(o.dtype) if m.training else None)
            trainer.optimizers[0].register_step_post_hook(lambda opt, args, kwargs: seen.setdefault("norms", []).append(
                torch.cat([p.grad.flatten() for p in module.parameters() if p.grad is not None]).norm().item()))

        def on_train_end(self, trainer, module):
            seen["steps"] = trainer.global_step

    ov = overrides(data, tmp_path / "r", **{"precision": "bf16-mixed", "gradient_clip_val": 1e-3, "accumulate_grad_batches": 2,
                                             "max_batches_per_epoch": 4, "curriculum.max_epochs": 1, "curriculum.alphas": "[1.0]",
                                             "lr_scaling": "linear", "lr": 1e-4})
    train(load_config(None, ov), callbacks=[Probe()])
    assert seen["lr"] == pytest.approx(2e-4)
    assert "global batch 4 sub-trajectories a step (2 a process x 1 processes x 2 accumulated), lr 0.0002" in capsys.readouterr().out
    assert seen["dtypes"] == {torch.bfloat16}
    assert seen["steps"] == 2
    assert len(seen["norms"]) == 2 and max(seen["norms"]) <= 1e-3 * 1.01  # the gradients each step took
    with pytest.raises(ValueError, match="precision must be one of"):
        load_config(None, overrides(data, tmp_path / "x", precision="fp8"))


def test_final_stage_rule_tests_a_last_stage_checkpoint(data, tmp_path):
    """``checkpoint_rule: final-stage``: best.ckpt is the best epoch of GA-CL's last stage (alpha
    0.1), whatever the earlier stages' validation values were."""
    from clvo.training.checkpoint import tested_checkpoint
    from clvo.training.config import load_config
    from clvo.training.run import train

    cfg = load_config(None, overrides(data, tmp_path / "r", **{"checkpoint_rule": "final-stage", "curriculum.preset": "ga-cl",
                                                               "curriculum.max_epochs": 2, "max_batches_per_epoch": 1}))
    out = train(cfg)
    t = tested_checkpoint(out / "checkpoints" / "best.ckpt")
    assert (t["rule"], t["stage"], t["alpha"], t["monitor"]) == ("final-stage", 2, 0.1, "val/final_stage")
    assert t["epoch"] in (5, 6) and t["monitor_value"] == pytest.approx(t["val_loss"])
    with pytest.raises(ValueError, match="checkpoint_rule must be best or final-stage"):
        load_config(None, overrides(data, tmp_path / "x", checkpoint_rule="last"))


def test_best_over_stages_on_the_validation_loss_warns(data, tmp_path):
    """Where validation is the loss (sequences too short for the devkit), its scale changes with
    alpha, so choosing best.ckpt over all of GA-CL's stages favours alpha = 1: training says so; the
    final-stage rule, or a curriculum of one alpha, does not warn."""
    import warnings

    from clvo.training.config import load_config
    from clvo.training.run import train

    quick = {"curriculum.max_epochs": 1, "max_batches_per_epoch": 1}
    with pytest.warns(UserWarning, match="checkpoint_rule=final-stage keeps the last stage's best"):
        train(load_config(None, overrides(data, tmp_path / "ga", **{"curriculum.preset": "ga-cl", **quick})))
    for name, extra in (("final", {"curriculum.preset": "ga-cl", "checkpoint_rule": "final-stage"}), ("rel", {"curriculum.preset": "relative"})):
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            train(load_config(None, overrides(data, tmp_path / name, **extra, **quick)))
        assert not [w for w in seen if "final-stage keeps" in str(w.message)], name


@pytest.mark.slow(20)
def test_validation_every_second_epoch_keeps_the_curriculums_epochs(data, tmp_path):
    """``check_val_every_n_epoch=2`` with two stages of at most 3 epochs: validation runs after
    epochs 1, 3, 5 and 7 only (0-based), each stage lasting 4 epochs (it ends at a validation), and
    the whole run the 8 epochs that gives."""
    from clvo.training.config import load_config
    from clvo.training.logs import csv_logs
    from clvo.training.run import train

    cfg = load_config(None, overrides(data, tmp_path / "r", **{"check_val_every_n_epoch": 2, "curriculum.alphas": "[1.0,0.5]",
                                                               "curriculum.max_epochs": 3, "max_batches_per_epoch": 1}))
    out = train(cfg)
    rows = [r for f in csv_logs(out / "csv") for r in csv.DictReader(f.open()) if r.get("val/loss")]
    assert [int(r["epoch"]) for r in rows] == [1, 3, 5, 7]
    assert [float(r["curriculum/stage"]) for r in rows] == [0.0, 0.0, 1.0, 1.0]
    state = final_state(out)
    assert state["epoch"] == 7 and state["clvo"]["curriculum"]["finished"]
    with pytest.raises(ValueError, match="check_val_every_n_epoch must be at least 1"):
        load_config(None, overrides(data, tmp_path / "x", check_val_every_n_epoch=0))


def test_deterministic_setting_is_checked(data, tmp_path):
    from clvo.training.config import load_config

    with pytest.raises(ValueError, match="deterministic must be true, warn or false"):
        load_config(None, overrides(data, tmp_path / "r", deterministic="sometimes"))


@pytest.mark.parametrize("frozen", [True, False])
def test_deepvo_starts_from_a_flownet_s_and_keeps_it_when_frozen(data, tmp_path, frozen):
    """flownet_s= copies a FlowNet2-S's conv1..conv6 into DeepVO's encoder (as Wang et al. start
    from FlowNetS); with model.freeze_flow the encoder leaves training as it came (its features
    cached, as CL-VO's frozen cascade's), without it the encoder learns."""
    from clvo.cli.main import main
    from clvo.models import FlowNet2S, save_flownet2

    torch.manual_seed(5)
    prior = save_flownet2(FlowNet2S(0.25), tmp_path / "FlowNet2-S_checkpoint.pth.tar")
    s = torch.load(prior, weights_only=True)["state_dict"]
    out = tmp_path / "run"
    assert main(["train", *overrides(data, out, **{"flownet_s": str(prior), "model.freeze_flow": str(frozen).lower()})]) == 0
    w = {k.removeprefix("model."): v for k, v in final_state(out)["state_dict"].items()}
    enc = [k for k in w if k.startswith("encoder.")]
    assert len(enc) == 18 and not any("conv6_1" in k or "deconv" in k or "predict" in k for k in enc)  # conv1..conv6, weights and biases
    same = [torch.equal(w[k], s[k.removeprefix("encoder.")]) for k in enc]
    assert all(same) if frozen else not any(same)


def test_a_flow_prior_must_match_the_model_and_exist(data, tmp_path, capsys):
    from clvo.cli.main import main
    from clvo.models import DeepVO, FlowNet2CSS, copy_flownets_into_deepvo, model_config, save_flownet2
    from clvo.training.config import load_config

    missing = tmp_path / "FlowNet2-S_checkpoint.pth.tar"
    assert main(["train", *overrides(data, tmp_path / "run", flownet_s=str(missing))]) == 2
    err = capsys.readouterr().err
    assert f"flownet_s={missing}: no such file" in err and "configs/flownets_tiny_synth.yaml" in err

    with pytest.raises(ValueError, match="flownet_s starts deepvo's flow network, but model.name is clvo"):
        load_config(None, ["model.name=clvo", "flownet_s=x.pth.tar", f"out={tmp_path}", "data.val=[01]"])
    with pytest.raises(ValueError, match="flownet2_css starts clvo's flow network, but model.name is deepvo"):
        load_config(None, ["model.name=deepvo", "flownet2_css=x.pth.tar", f"out={tmp_path}", "data.val=[01]"])
    css = save_flownet2(FlowNet2CSS(0.25, 8), tmp_path / "css.pth.tar")
    with pytest.raises(ValueError, match="starts from a FlowNet2-S checkpoint"):
        copy_flownets_into_deepvo(DeepVO(model_config("deepvo", "tiny")), css)
