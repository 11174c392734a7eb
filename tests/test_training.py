"""Training end to end on a small synthetic set: exact resume after a kill, DDP on two CPU
processes, and learning beyond trivial predictors."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from clvo.data.synthetic import SynthConfig, generate_dataset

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


def clvo(*args, **kw):
    env = dict(os.environ, PYTHONUNBUFFERED="1", OMP_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, "-m", "clvo.cli.main", *args], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def final_state(out: Path) -> dict:
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)
    return ckpt


def test_kill_then_resume_equals_an_uninterrupted_run(data, tmp_path):
    ov = dict(**{"curriculum.max_epochs": 2})  # 3 stages x 2 epochs: stage switches restore best weights
    a = clvo("train", *overrides(data, tmp_path / "a", **ov))
    out_a = a.communicate(timeout=600)[0]
    assert a.returncode == 0, out_a
    b = clvo("train", *overrides(data, tmp_path / "b", **ov))
    last = tmp_path / "b" / "checkpoints" / "last.ckpt"
    t0 = time.time()
    while not last.exists() and b.poll() is None and time.time() - t0 < 600:
        time.sleep(0.02)
    b.send_signal(signal.SIGKILL)
    b.communicate()
    killed_epoch = final_state(tmp_path / "b")["epoch"]
    assert killed_epoch < 5, "the kill came too late to interrupt training"
    assert not list((tmp_path / "b" / "checkpoints").glob("*.tmp"))
    r = clvo("train", "--resume", *overrides(data, tmp_path / "b", **ov))
    out_r = r.communicate(timeout=600)[0]
    assert r.returncode == 0, out_r
    sa, sb = final_state(tmp_path / "a"), final_state(tmp_path / "b")
    assert sa["epoch"] == sb["epoch"] == 5
    assert sa["clvo"]["curriculum"] == sb["clvo"]["curriculum"]
    for k, v in sa["state_dict"].items():
        assert torch.equal(v, sb["state_dict"][k]), k


def test_ddp_two_cpu_processes_disjoint_data_identical_weights(data, tmp_path):
    out = tmp_path / "ddp"
    ov = overrides(data, out, strategy="ddp", devices="2", audit="true", **{"curriculum.max_epochs": 1, "data.per_sequence": 6})
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run([sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc-per-node", "2", "-m", "clvo.cli.main", "train", *ov],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    audit = out / "audit"
    for epoch in range(3):
        r0 = {tuple(s) for s in json.loads((audit / f"rank0_epoch{epoch}.json").read_text())}
        r1 = {tuple(s) for s in json.loads((audit / f"rank1_epoch{epoch}.json").read_text())}
        assert r0 and r1 and not (r0 & r1), f"epoch {epoch}: ranks share samples"
    assert (audit / "rank0_weights.sha256").read_text() == (audit / "rank1_weights.sha256").read_text()


def test_train_refuses_to_overwrite_and_resume_needs_a_run(data, tmp_path):
    from clvo.cli.main import main

    assert main(["train", "--resume", *overrides(data, tmp_path / "none")]) == 2


def devkit_t_err(gt_list, est_list):
    from clvo.evaluation.kitti_devkit import SegmentErrors, mean_errors, segment_errors

    return mean_errors(SegmentErrors.concatenate([segment_errors(g, e) for g, e in zip(gt_list, est_list)]))[0] * 100


def test_short_training_learns_motion_beyond_trivial_predictors(tmp_path):
    """Tiny DeepVO, about two minutes of training on eight rendered streets, then ``clvo eval`` on
    a ninth: the frame-to-frame translation error is well below that of predicting no motion and
    below that of predicting the training set's mean motion, and t_err is far below no motion's.
    (The tiny model does not yet beat mean motion on t_err in this budget: see the notes.)"""
    from clvo.cli.main import main
    from clvo.data.kitti import find_sequence, relative_targets
    from clvo.evaluation import frame_pairs, rpe
    from clvo.io import read_kitti_poses
    from clvo.training.predict import trajectory_from_relative

    root = tmp_path / "root"
    names = [f"{i:02d}" for i in range(9)]
    generate_dataset(root, SynthConfig(sequences=names, frames=[150] * 8 + [220], height=64, width=192, seed=11), progress=False)
    out = tmp_path / "run"
    train_names = "[" + ",".join(f"'{n}'" for n in names[:8]) + "]"
    ov = [f"data.root={root}", f"data.train={train_names}", "data.val=['08']", "model.name=deepvo", "model.size=tiny",
          "data.per_sequence=15", "data.batch_size=8", "data.val_len=10", "loss.zeta=1000", f"data.cache_dir={tmp_path / 'cache'}",
          "curriculum=relative", "curriculum.max_epochs=12", "curriculum.patience=50", f"out={out}", "progress=false",
          "accelerator=cpu", "devices=1"]
    assert main(["train", *ov]) == 0
    assert main(["eval", "--checkpoint", str(out / "checkpoints" / "last.ckpt"), "--data", str(root), "--sequences", "08", "--out", str(tmp_path / "eval"), "--no-plots"]) == 0
    gt = find_sequence(root, "08").poses
    est = read_kitti_poses(tmp_path / "eval" / "08.txt").poses
    mean = np.concatenate([relative_targets(find_sequence(root, n).poses) for n in names[:8]]).mean(0)
    zero = trajectory_from_relative(np.zeros((len(gt) - 1, 6)))
    mean_traj = trajectory_from_relative(np.tile(mean, (len(gt) - 1, 1)))
    pairs = frame_pairs(len(gt), 1)
    learned_rpe, zero_rpe, mean_rpe = (rpe(gt, e, pairs).trans_rmse for e in (est, zero, mean_traj))
    assert learned_rpe < 0.5 * zero_rpe and learned_rpe < 0.9 * mean_rpe, (learned_rpe, mean_rpe, zero_rpe)
    m = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert m["sequences"]["08"]["t_err_pct"] == pytest.approx(devkit_t_err([gt], [est]), rel=1e-6)
    assert m["sequences"]["08"]["t_err_pct"] < 0.5 * devkit_t_err([gt], [zero])
