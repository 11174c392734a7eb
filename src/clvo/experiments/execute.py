"""Executing one run of a plan (``experiments.runs``), by its kind.

A learned run trains (``clvo train``'s code, resumed from ``checkpoints/last.ckpt`` when a
previous attempt was interrupted), then predicts every test sequence with ``best.ckpt`` (chosen
on validation data only) into ``test/NN.txt``; a checkpoint run predicts with a given model file,
an adapted run with that file after ``clvo adapt`` on each test sequence's frames, a road-scaled run
with its poses' lengths read off the road (``clvo infer --camera-height``). A classical run
writes ``test/NN.txt`` and the per-frame logs. ``done.json``, written last, marks a finished run
(with the absolute paths of the trajectory and ground-truth files); a repeat skips it.
"""

import importlib.util
import json
import shlex
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from ..training.checkpoint import tested_checkpoint
from ..training.predict import predict_sequences
from .plan import Plan
from .runs import Run, reference_files, resolve, run_config

PEER_SCRIPT = Path(__file__).resolve().parents[3] / "benchmarks" / "peers" / "run_orbslam3.py"


def execute(plan: Plan, plan_file: Path, run: Run, root: str, factor: float = 1.0, progress: bool = True, runtime: str = "torch") -> str:
    """Run (or finish) one run; returns ``done``, ``skipped`` or ``not run: REASON``. A run that
    another process is executing (``--print-commands`` lines started twice) is refused. ``runtime``:
    what learned and checkpoint rows predict their test sequences on (torch, or onnx: exported once,
    streamed by ONNX Runtime on the CPU); done.json records it."""
    if run.finished():
        return "skipped"
    run.dir.mkdir(parents=True, exist_ok=True)
    with run_lock(run):
        return _execute(plan, plan_file, run, root, factor, progress, runtime)


@contextmanager
def run_lock(run: Run):
    """An exclusive advisory lock on ``DIR/runs/METHOD/seedK/lock``, released when the process ends
    however it ends (a kill leaves nothing to clean up)."""
    from ..io.locks import pid_lock

    with pid_lock(run.dir / "lock", lambda pid: RunningElsewhere(f"{run.dir}: another process (pid {pid}) is running {run.label}; "
                                                                 "wait for it, or stop it first")):
        yield


class RunningElsewhere(FileExistsError):
    pass


def _execute(plan: Plan, plan_file: Path, run: Run, root: str, factor: float, progress: bool, runtime: str) -> str:
    if run.finished():
        return "skipped"
    t0 = time.time()
    kind, wall, tested, trained_on = run.method.kind, None, None, None
    test_root = plan.data.test_root or root
    if kind == "orbslam3":
        reason = orbslam3_missing()
        if reason:
            run.not_run_file.write_text(json.dumps({"reason": reason}) + "\n")
            return f"not run: {reason}"
        files = _orbslam3(plan, run, test_root)
    elif kind == "learned":
        files, wall, trained_on = _learned(plan, plan_file, run, root, factor, progress, runtime)
        tested = tested_checkpoint(run.dir / "checkpoints" / "best.ckpt")
    elif kind == "checkpoint":
        files = predict_sequences(Path(resolve(run.method.checkpoint, plan_file)), test_root, plan.data.test, run.dir / "test", progress=progress,
                                  runtime=runtime)
    elif kind == "adapted":
        files = _adapted(plan, plan_file, run, test_root, progress)
    elif kind == "road-scaled":
        files = _road_scaled(plan, plan_file, run, test_root)
    elif kind == "mean-motion":
        files = _mean_motion(plan, run, root)
    else:
        files = _classical(plan, run, test_root, progress)
    run.not_run_file.unlink(missing_ok=True)
    protocol, alignment = ("kitti-odom-eval", "7dof") if kind == "orbslam3" else ("devkit", "none")
    done = {"method": run.method.name, "kind": kind, "seed": run.seed, "protocol": protocol, "alignment": alignment,
            "wall_s": round(time.time() - t0 if wall is None else wall, 1),
            "trajectories": {n: str(Path(p).resolve()) for n, p in files.items()}, **reference_files(test_root, files),
            **({"tested": tested} if tested else {}), **({"trained_on": trained_on} if trained_on else {}),
            **({"runtime": runtime} if kind in ("learned", "checkpoint") else {})}
    tmp = run.done_file.with_suffix(".tmp")
    tmp.write_text(json.dumps(done, indent=2) + "\n")
    tmp.replace(run.done_file)
    return "done"


def _learned(plan: Plan, plan_file: Path, run: Run, root: str, factor: float, progress: bool,
             runtime: str) -> tuple[dict[str, Path], float, dict | None]:
    """Train (or resume), then predict the test sequences; also the seconds both took (training
    timed by the attempt that finished it) and what it trained on (:func:`machine`)."""
    from ..training.run import train

    trained = run.dir / "trained.json"
    if not trained.is_file():
        cfg = run_config(plan, plan_file, run, root, factor, progress)
        t0 = time.time()
        train(cfg, resume=(run.dir / "checkpoints" / "last.ckpt").is_file())
        trained.write_text(json.dumps({"train_wall_s": round(time.time() - t0, 1), "trained_on": machine()}) + "\n")
    t0 = time.time()
    files = predict_sequences(run.dir / "checkpoints" / "best.ckpt", plan.data.test_root or root, plan.data.test, run.dir / "test", progress=progress,
                              runtime=runtime)
    record = json.loads(trained.read_text())
    return files, record["train_wall_s"] + time.time() - t0, record.get("trained_on")


def machine() -> dict:
    """What a run trained on, since the same seed trains other weights on another CPU or thread
    count (README, "Same seed, another machine"): the processor, torch's threads, the GPU if any."""
    import platform

    import torch

    cpu = platform.processor() or platform.machine()
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cpu": cpu, "threads": torch.get_num_threads(), "gpu": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None}


def _adapted(plan: Plan, plan_file: Path, run: Run, root: str, progress: bool) -> dict[str, Path]:
    """The checkpoint adapted (clvo adapt) on each test sequence's own frames, seeded by the run's
    seed, then run on them; the sequence's poses are not read. Logs in ``test/NN_adapt.json``."""
    from ..adaptation.adapt import adapt_recording
    from ..adaptation.config import config_from_overrides
    from ..io import write_kitti_poses
    from ..recordings.readers import read_kitti
    from ..training.predict import trajectory_from_relative

    cfg = config_from_overrides(run.method.overrides, seed=run.seed)
    checkpoint = resolve(run.method.checkpoint, plan_file)
    files = {}
    for name in plan.data.test:
        res = adapt_recording(checkpoint, read_kitti(root, name, "auto"), cfg, progress=progress, device="auto")  # as predict_sequences
        files[name] = write_kitti_poses(run.dir / "test" / f"{name}.txt", trajectory_from_relative(res["after"]))
        (run.dir / "test" / f"{name}_adapt.json").write_text(json.dumps(res["log"], indent=2) + "\n")
    return files


def _road_scaled(plan: Plan, plan_file: Path, run: Run, root: str) -> dict[str, Path]:
    """The checkpoint's poses of each test sequence with their lengths read off the road (clvo infer
    --camera-height; with refine_steps, their rotations and directions refined on the flow first, --refine);
    the sequence's poses are not read. Logs in ``test/NN_road_scale.json``."""
    from ..adaptation.config import config_from_overrides
    from ..adaptation.geometric import geometric_poses
    from ..io import write_kitti_poses
    from ..recordings.readers import read_kitti
    from ..training.predict import trajectory_from_relative

    cfg = config_from_overrides(run.method.overrides)
    checkpoint = resolve(run.method.checkpoint, plan_file)
    files = {}
    for name in plan.data.test:
        res = geometric_poses(checkpoint, read_kitti(root, name, "auto"), cfg, device="auto")  # as predict_sequences
        files[name] = write_kitti_poses(run.dir / "test" / f"{name}.txt", trajectory_from_relative(res["after"]))
        (run.dir / "test" / f"{name}_road_scale.json").write_text(json.dumps(res["log"], indent=2) + "\n")
    return files


def _classical(plan: Plan, run: Run, root: str, progress: bool) -> dict[str, Path]:
    from ..baselines.sequence import run_baseline, write_log
    from ..io import write_kitti_poses

    files = {}
    for name in plan.data.test:
        poses, log = run_baseline(run.method.kind, root, name, progress=progress)
        files[name] = write_kitti_poses(run.dir / "test" / f"{name}.txt", poses)
        write_log(run.dir / "test" / f"{name}_log.csv", log)
    return files


def _mean_motion(plan: Plan, run: Run, root: str) -> dict[str, Path]:
    """The trivial predictor a learned row must beat: every frame moves by the mean relative pose
    of the training frames (validation tails excluded), from the poses alone."""
    import numpy as np

    from ..io import read_kitti_poses, write_kitti_poses
    from ..recordings.readers.kitti import find_sequence
    from ..training.data import tail_cut
    from ..training.predict import trajectory_from_relative
    from ..training.subtrajectories import relative_targets

    rel = []
    for name in plan.data.train:
        poses = read_kitti_poses(Path(root) / "poses" / f"{name}.txt").poses
        rel.append(relative_targets(poses[: tail_cut(len(poses), plan.data.val_from_train)]))
    mean = np.concatenate(rel).astype(np.float64).mean(0)
    files = {}
    for name in plan.data.test:
        n = len(find_sequence(plan.data.test_root or root, name, need_poses=False).images)
        files[name] = write_kitti_poses(run.dir / "test" / f"{name}.txt", trajectory_from_relative(np.tile(mean, (n - 1, 1))))
    (run.dir / "mean_motion.txt").write_text(" ".join(f"{v:.9g}" for v in mean) + "  # tx ty tz rx ry rz per frame\n")
    return files


def orbslam3_missing() -> str:
    """Why the ORB-SLAM3 row cannot run here, or "" (it runs as a separate program: GPL code is
    never imported by clvo)."""
    if importlib.util.find_spec("pyorbslam3") is None:
        return "pyorbslam3 is not installed (pip install -e '.[dev,peers]')"
    if not PEER_SCRIPT.is_file():
        return f"{PEER_SCRIPT} is missing (it ships with the repository, not the wheel)"
    return ""


def _orbslam3(plan: Plan, run: Run, root: str) -> dict[str, Path]:
    out = run.dir / "test"
    cmd = [sys.executable, str(PEER_SCRIPT), "--data", root, "--sequences", *plan.data.test, "--out", str(out)]
    with open(run.dir / "orbslam3.log", "w") as log:
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
    if rc:
        raise RuntimeError(f"{shlex.join(cmd)} failed with exit {rc}; see {run.dir / 'orbslam3.log'}")
    return {n: out / f"{n}.txt" for n in plan.data.test}
