"""Fault injection in training: kills at random moments (some in the middle of a checkpoint write),
a full disk, a NaN loss, two processes on one run folder; and checkpoints that would run code."""

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from clvo.cli.main import main
from clvo.synth import SynthConfig, generate_dataset

from . import forked


@pytest.fixture(autouse=True)
def quiet_logging_errors(monkeypatch):
    """In-process runs: Lightning's log handlers may hold an earlier test's captured stream."""
    import logging

    monkeypatch.setattr(logging, "raiseExceptions", False)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("fault_data")
    generate_dataset(d / "root", SynthConfig(sequences=["00", "01"], frames=[40, 30], height=64, width=192, seed=8), progress=False)
    return d


def overrides(data, out, epochs=7, **extra):
    base = {"model.name": "deepvo", "model.size": "tiny", "data.root": str(data / "root"), "data.train": "[00]", "data.val": "[01]",
            "data.test": "[]", "data.per_sequence": 2, "data.batch_size": 2, "data.min_len": 3, "data.max_len": 4, "data.val_len": 10,
            "data.cache_dir": str(data / "cache"), "curriculum.max_epochs": epochs, "curriculum.patience": 50, "lr_decay": 0.9,
            "out": str(out), "progress": "false", "accelerator": "cpu", "devices": "1", "seed": 3}
    base.update(extra)
    return [f"{k}={v}" for k, v in base.items()]


def start(args, log: Path, pause=0.0) -> forked.Run:
    """``clvo args`` in a process of its own whose checkpoint writes pause half done for ``pause`` s."""
    return forked.start(forked.main_with_slow_saves, args, log, env={"CLVO_TEST_SAVE_PAUSE": str(pause)})


def checkpoints_load(run: Path) -> int:
    n = 0
    for p in [*run.glob("checkpoints/*.ckpt"), *run.glob("*.pt")]:
        torch.load(p, map_location="cpu", weights_only=True)
        n += 1
    return n


@pytest.mark.slow(80)
def test_ten_kills_at_random_moments_lose_nothing(data, tmp_path):
    """36 epochs; each attempt is killed after one to three checkpoint writes, so ten kills fit."""
    ref = start(["train", *overrides(data, tmp_path / "ref", epochs=12)], tmp_path / "ref.log")
    out = ref.communicate(timeout=900)
    assert ref.returncode == 0, out
    rng = np.random.default_rng(11)
    run = tmp_path / "run"
    kills, mid_write, loaded = 0, 0, 0
    while kills < 10:
        resume = (run / "checkpoints" / "last.ckpt").exists()
        during_write = kills in (2, 6)
        p = start(["train", *(["--resume"] if resume else []), *overrides(data, run, epochs=12)], tmp_path / f"kill{kills}.log",
                  pause=2.0 if during_write else 0.0)
        # Kill after a random number of checkpoint writes and a random pause: in an epoch, in a
        # validation, or (pause 0) as a write begins; or, twice, while a write is half done.
        wanted, writes = (1 if during_write else int(rng.integers(1, 4))), 0
        while p.poll() is None and writes < wanted:
            writes += p.readline().startswith("WRITING")
        if p.poll() is not None:
            pytest.fail(f"the run finished before kill {kills + 1}: lengthen it")
        if not during_write:
            time.sleep(rng.uniform(0.0, 0.5))
        p.kill()
        kills += 1
        mid_write += during_write
        loaded += checkpoints_load(run)
    p = start(["train", "--resume", *overrides(data, run, epochs=12)], tmp_path / "resumed.log")
    out = p.communicate(timeout=900)
    assert p.returncode == 0, out
    assert checkpoints_load(run) >= 2 and not list(run.rglob("*.tmp"))
    a = torch.load(tmp_path / "ref" / "checkpoints" / "last.ckpt", weights_only=True)
    b = torch.load(run / "checkpoints" / "last.ckpt", weights_only=True)
    assert a["epoch"] == b["epoch"] == 35 and mid_write == 2 and loaded > 0
    for k, v in a["state_dict"].items():
        assert torch.equal(v, b["state_dict"][k]), k


@pytest.mark.slow(30)
def test_a_kill_after_the_next_stage_saved_its_best_still_restores_the_stage_that_ended(data, tmp_path):
    """Stages of two epochs: epoch 2 begins stage 1 from stage 0's best weights, improves (the
    stage's first validation) and saves stage 1's best before last.ckpt. Killed while that
    last.ckpt is half written, the run resumes from epoch 1's, so it must restore stage 0's best
    again, not the stage-1 weights saved in between (a single stage-best file used to hold those).
    Once finished, no stage-best file is left."""
    ref = start(["train", *overrides(data, tmp_path / "ref", epochs=2)], tmp_path / "ref.log")
    out = ref.communicate(timeout=600)
    assert ref.returncode == 0, out
    run = tmp_path / "run"
    p = start(["train", *overrides(data, run, epochs=2)], tmp_path / "killed.log", pause=1.0)
    lasts = 0
    while p.poll() is None and lasts < 3:
        line = p.readline()
        lasts += line.startswith("WRITING") and "last.ckpt" in line
    assert p.poll() is None, "the run finished before epoch 2's last.ckpt"
    p.kill()
    assert torch.load(run / "checkpoints" / "last.ckpt", weights_only=True)["epoch"] == 1
    torch.save({}, run / "stage_best.pt")  # as a run begun before one file a stage left it
    p = start(["train", "--resume", *overrides(data, run, epochs=2)], tmp_path / "resumed.log")
    out = p.communicate(timeout=600)
    assert p.returncode == 0, out
    a = torch.load(tmp_path / "ref" / "checkpoints" / "last.ckpt", weights_only=True)
    b = torch.load(run / "checkpoints" / "last.ckpt", weights_only=True)
    assert a["epoch"] == b["epoch"] == 5
    for k, v in a["state_dict"].items():
        assert torch.equal(v, b["state_dict"][k]), k
    assert not list(run.glob("stage_best*")), "a finished run keeps no stage-best weights"


def test_a_full_disk_keeps_the_previous_checkpoint(data, tmp_path, monkeypatch, capsys):
    import errno

    calls = {"n": 0}
    real = torch.save

    def full_after_three(obj, f, *a, **k):
        if Path(f).name.startswith("last.ckpt.") and str(f).endswith(".tmp"):
            calls["n"] += 1
            if calls["n"] == 3:
                Path(f).write_bytes(b"\\0" * 100)  # a part of it reached the disk
                raise OSError(errno.ENOSPC, "No space left on device")
        return real(obj, f, *a, **k)

    monkeypatch.setattr(torch, "save", full_after_three)  # clvo.io.atomic saves through torch.save
    assert main(["train", *overrides(data, tmp_path / "r", epochs=2)]) == 2
    err = capsys.readouterr().err
    assert "last.ckpt: could not be written (No space left on device); the previous one is intact" in err and "Traceback" not in err
    last = torch.load(tmp_path / "r" / "checkpoints" / "last.ckpt", weights_only=True)
    assert last["epoch"] == 1  # the second epoch's checkpoint, written before the disk filled
    assert not list((tmp_path / "r").rglob("*.tmp"))


def test_a_nan_loss_stops_naming_the_step_and_keeps_the_last_good_checkpoint(data, tmp_path, monkeypatch, capsys):
    from clvo.training.module import VOModule

    real = VOModule._loss

    def poisoned(self, batch):
        terms = real(self, batch)
        if self.training and self.global_step == 5:
            terms.total = terms.total * float("nan")
        return terms

    monkeypatch.setattr(VOModule, "_loss", poisoned)
    assert main(["train", *overrides(data, tmp_path / "r", epochs=3)]) == 2
    err = capsys.readouterr().err
    assert "training loss is nan at step 5" in err and "last.ckpt" in err and "Traceback" not in err
    last = torch.load(tmp_path / "r" / "checkpoints" / "last.ckpt", weights_only=True)
    assert last["global_step"] <= 5
    assert all(torch.isfinite(v).all() for v in last["state_dict"].values() if v.is_floating_point())


def test_a_second_run_on_the_same_folder_is_refused(data, tmp_path):
    first = start(["train", *overrides(data, tmp_path / "r")], tmp_path / "first.log", pause=20.0)  # holds its first write (before last.ckpt exists)
    while first.poll() is None and not first.readline().startswith("WRITING"):
        pass
    second = forked.start(main, ["train", *overrides(data, tmp_path / "r")], tmp_path / "second.log")
    out = second.communicate(timeout=600)
    first.kill()
    assert second.returncode == 2 and "another process" in out and "is training into this folder" in out
    assert "Traceback" not in out


class RunsCode:
    def __reduce__(self):
        return (os.system, (f"touch {MARKER}",))


MARKER = Path("/tmp") / f"clvo_pickle_ran_{os.getpid()}"


@pytest.mark.parametrize("command", ["infer", "flow-eval", "resume"])
def test_a_checkpoint_that_would_run_code_is_refused(data, tmp_path, capsys, command):
    MARKER.unlink(missing_ok=True)
    bad = tmp_path / "bad.ckpt"
    torch.save({"state_dict": {}, "clvo": {"config": RunsCode()}}, bad)
    if command == "infer":
        argv = ["infer", "--checkpoint", str(bad), "--images", str(data / "root" / "sequences" / "00" / "image_2"), "--out", str(tmp_path / "t.txt")]
    elif command == "flow-eval":
        argv = ["flow-eval", "--checkpoint", str(bad), "--data", str(data / "root"), "--sequences", "00", "--out", str(tmp_path / "f")]
    else:
        (tmp_path / "r" / "checkpoints").mkdir(parents=True)
        bad.rename(tmp_path / "r" / "checkpoints" / "last.ckpt")
        argv = ["train", "--resume", *overrides(data, tmp_path / "r")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "refused" in err and "Traceback" not in err
    assert not MARKER.exists(), "unpickling ran the code"


def test_processes_saving_one_checkpoint_at_once_leave_it_whole(tmp_path):
    """The ranks of a DDP ``clvo pretrain-flow`` each save a stage's checkpoint to one path at the
    same moment: every save succeeds and what is left loads whole (each writes its own temporary)."""
    target = tmp_path / "stage.pt"
    code = ("import sys, torch\nfrom clvo.io.atomic import atomic_torch_save\n"
            "x = torch.full((1 << 21,), float(sys.argv[2]))\n"
            "for _ in range(200):\n    atomic_torch_save({'x': x}, sys.argv[1])\n")
    procs = [subprocess.Popen([sys.executable, "-c", code, str(target), str(k)], stderr=subprocess.PIPE, text=True) for k in (1, 2)]
    errors = [p.communicate(timeout=120)[1] for p in procs]
    assert all(p.returncode == 0 for p in procs), errors
    x = torch.load(target)["x"]
    assert x.shape == (1 << 21,) and float(x[0]) in (1.0, 2.0) and bool((x == x[0]).all())
    assert not list(tmp_path.glob("*.tmp"))
