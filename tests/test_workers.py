"""DataLoader workers end with the process that started them (``training.workers``), under each
start method, and still seed their generators as Lightning's own worker_init_fn does."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")

# a parent that starts two workers (one asking to end with it, one not) and sleeps; argv: folder, start method, delay
PARENT = """
import multiprocessing, os, sys, time
from clvo.training.workers import end_with_parent

def worker(folder, name, ask, delay):
    time.sleep(delay)
    if ask:
        end_with_parent()
    open(os.path.join(folder, name), "w").write(str(os.getpid()))
    time.sleep(120)

if __name__ == "__main__":
    folder, method, delay = sys.argv[1], sys.argv[2], float(sys.argv[3])
    ctx = multiprocessing.get_context(method)
    for name, ask in (("asked", True), ("control", False)):
        ctx.Process(target=worker, args=(folder, name, ask, delay)).start()
    if delay:
        os._exit(0)  # gone before the workers ask
    time.sleep(120)
"""


def state(pid: int) -> str:
    """The process's state letter (Z: ended, not yet reaped), or '' where it is gone."""
    try:
        return next(line.split()[1] for line in Path(f"/proc/{pid}/status").read_text().splitlines() if line.startswith("State:"))
    except FileNotFoundError:
        return ""


def started(folder: Path, names: set, timeout: float) -> dict:
    pids, t0 = {}, time.time()
    while set(pids) != names and time.time() - t0 < timeout:
        pids = {p.name: int(p.read_text()) for p in folder.iterdir() if p.read_text()}
        time.sleep(0.05)
    return pids


@pytest.mark.parametrize("method", ["fork", "spawn", "forkserver"])
def test_a_worker_that_asked_is_killed_with_its_parent_and_one_that_did_not_lives_on(tmp_path, method):
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    (tmp_path / "out").mkdir()
    parent = subprocess.Popen([sys.executable, str(script), str(tmp_path / "out"), method, "0"])
    pids = {}
    try:
        pids = started(tmp_path / "out", {"asked", "control"}, 120)
        assert set(pids) == {"asked", "control"}
        parent.kill()
        parent.wait(timeout=30)
        t0 = time.time()
        while state(pids["asked"]) not in ("", "Z") and time.time() - t0 < 15:
            time.sleep(0.05)
        assert state(pids["asked"]) in ("", "Z"), (state(pids["asked"]), state(pids["control"]))
        assert state(pids["control"]) not in ("", "Z"), state(pids["control"])  # without the request an orphan lives on
    finally:
        parent.kill()
        for pid in pids.values():
            subprocess.run(["kill", "-9", str(pid)], capture_output=True)


def test_a_worker_whose_parent_is_gone_before_it_asks_ends_at_once(tmp_path):
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    (tmp_path / "out").mkdir()
    subprocess.run([sys.executable, str(script), str(tmp_path / "out"), "fork", "1.0"], timeout=120)
    pids = started(tmp_path / "out", {"control"}, 30)
    try:
        assert "control" in pids
        time.sleep(1.0)
        assert not (tmp_path / "out" / "asked").exists()
    finally:
        for pid in pids.values():
            subprocess.run(["kill", "-9", str(pid)], capture_output=True)


SEEDING = """
import os, pickle, random, functools, multiprocessing
import numpy as np, torch
from lightning.fabric.utilities.rank_zero import rank_zero_only
from lightning.fabric.utilities.seed import pl_worker_init_function
from clvo.training.workers import WorkerInit

def draws(init):
    torch.manual_seed(1234)
    init(3)
    return torch.rand(1).item(), random.random(), float(np.random.rand())

def spawned(blob, q):
    q.put(draws(pickle.loads(blob)))

if __name__ == "__main__":
    rank_zero_only.rank = 1  # as a second DDP process's
    lightning = draws(functools.partial(pl_worker_init_function, rank=1))
    assert draws(WorkerInit()) == lightning  # a forked worker's own copy of the rank
    rank0 = draws(functools.partial(pl_worker_init_function, rank=0))
    assert rank0 != lightning
    ctx = multiprocessing.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=spawned, args=(pickle.dumps(WorkerInit()), q))
    p.start()
    assert q.get(timeout=120) == lightning  # the rank of the process that pickled it, not the spawned one's default 0
    p.join()
    os.environ.pop("PL_SEED_WORKERS")
    torch.manual_seed(1234)
    WorkerInit()(3)
    assert torch.rand(1).item() != lightning[0]  # no seeding asked for: none done
"""


def test_workers_are_seeded_as_lightnings_own_init_seeds_them_rank_included(tmp_path):
    script = tmp_path / "seeding.py"
    script.write_text(SEEDING)
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=180,
                       env={**os.environ, "PL_SEED_WORKERS": "1"})
    assert r.returncode == 0, r.stderr
