"""DataLoader workers end with the process that started them (``training.workers``), and still
seed their generators as Lightning's own worker_init_fn does."""

import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")

FORK = """
import os, sys, time
from clvo.training.workers import die_with_parent
for name, ask in (("asked", True), ("control", False)):
    if os.fork() == 0:
        if ask:
            die_with_parent(os.getppid())
        open(os.path.join(sys.argv[1], name), "w").write(str(os.getpid()))
        time.sleep(120)
        os._exit(0)
time.sleep(120)
"""


def state(pid: int) -> str:
    """The process's state letter (Z: ended, not yet reaped), or '' where it is gone."""
    try:
        return next(line.split()[1] for line in Path(f"/proc/{pid}/status").read_text().splitlines() if line.startswith("State:"))
    except FileNotFoundError:
        return ""


def test_a_worker_that_asked_is_killed_with_its_parent_and_one_that_did_not_lives_on(tmp_path):
    parent = subprocess.Popen([sys.executable, "-c", FORK, str(tmp_path)])
    pids = {}
    try:
        t0 = time.time()
        while len(pids) < 2 and time.time() - t0 < 60:
            pids = {p.name: int(p.read_text()) for p in tmp_path.iterdir() if p.read_text()}
            time.sleep(0.05)
        assert set(pids) == {"asked", "control"}
        parent.kill()
        parent.wait(timeout=30)
        t0 = time.time()
        while state(pids["asked"]) not in ("", "Z") and time.time() - t0 < 10:
            time.sleep(0.05)
        assert state(pids["asked"]) in ("", "Z")
        assert state(pids["control"]) not in ("", "Z")  # without the request an orphan lives on
    finally:
        parent.kill()
        for pid in pids.values():
            subprocess.run(["kill", "-9", str(pid)], capture_output=True)


def test_a_worker_whose_parent_is_already_gone_ends_at_once():
    code = "from clvo.training.workers import die_with_parent; die_with_parent(1); print('alive')"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "alive" not in r.stdout


def test_workers_are_seeded_as_lightnings_own_init_seeds_them():
    code = """
import os, random, torch
import numpy as np
from lightning.fabric.utilities.seed import pl_worker_init_function
from clvo.training.workers import WorkerInit
draws = []
for init in (WorkerInit(os.getppid()), pl_worker_init_function):
    torch.manual_seed(1234)
    init(3)
    draws.append((torch.rand(1).item(), random.random(), np.random.rand()))
assert draws[0] == draws[1], draws
torch.manual_seed(1234)
os.environ.pop("PL_SEED_WORKERS")
WorkerInit(os.getppid())(3)
assert torch.rand(1).item() != draws[0][0]  # no seeding asked for: none done
"""
    env = {**__import__("os").environ, "PL_SEED_WORKERS": "1"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
