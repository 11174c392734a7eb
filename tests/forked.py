"""Runs of ``clvo`` for the kill tests, forked from a process that has imported torch, Lightning and
clvo once (multiprocessing's fork server). Started as ``python -m clvo.cli.main``, each of the ten
kills' dozen runs spent about 5 s of its few importing them. A forked run is a process of its own,
with its own output file, and a SIGKILL ends it as it ends any process."""

import atexit
import multiprocessing
import multiprocessing.util  # registers its exit handler, which waits for live children, before ours
import os
import sys
import time
from pathlib import Path

PRELOAD = ["torch", "lightning.pytorch", "clvo.cli.main", "clvo.training.run"]
_context = None
_started: list = []


@atexit.register
def _kill_the_living():
    """A test that failed between a start and its kill leaves a run going; multiprocessing would wait
    for it at exit (its own exit handler, registered before this one, runs after it)."""
    for run in _started:
        if run.process.is_alive():
            run.process.kill()


def _fork_server():
    global _context
    if _context is None:
        _context = multiprocessing.get_context("forkserver")
        _context.set_forkserver_preload(PRELOAD)
    return _context


def _child(target, args, log, env, new_session):
    if new_session:
        os.setsid()
    # the fork server's start method is inherited as the default one: a DataLoader's workers would be
    # started through a fork server of their own, which imports torch again each epoch
    multiprocessing.set_start_method(None, force=True)
    os.environ.update(env)
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)
    sys.stdout = open(1, "w", buffering=1, closefd=False)
    sys.stderr = open(2, "w", buffering=1, closefd=False)
    import torch

    torch.set_num_threads(int(env.get("OMP_NUM_THREADS", torch.get_num_threads())))
    try:
        code = target(list(args))
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
    sys.exit(code)


class Run:
    """A started run, read like a ``subprocess.Popen`` of it: ``readline`` follows its output as it is
    written and returns "" once it has ended; ``communicate`` waits and returns all it wrote."""

    def __init__(self, target, args, log: Path, env: dict, new_session: bool):
        self.log = log
        log.write_text("")
        self.process = _fork_server().Process(target=_child, args=(target, tuple(args), str(log), env, new_session))
        self.process.start()
        self.pid = self.process.pid
        self._reader = open(log)
        self._pending = ""
        _started.append(self)

    @property
    def returncode(self):
        return self.process.exitcode

    def poll(self):
        return self.process.exitcode

    def readline(self, timeout: float = 600) -> str:
        deadline = time.monotonic() + timeout
        while True:
            ended = self.poll() is not None
            self._pending += self._reader.readline()
            if self._pending.endswith("\n") or ended:
                line, self._pending = self._pending, ""
                return line
            if time.monotonic() > deadline:
                self.kill()
                raise TimeoutError(f"{self.log}: no line for {timeout} s; the run was killed")
            time.sleep(0.01)

    def kill(self):
        self.process.kill()
        self.process.join()

    def communicate(self, timeout=None) -> str:
        self.process.join(timeout)
        if self.process.exitcode is None:
            self.kill()
            raise TimeoutError(f"{self.log}: the run did not end within {timeout} s")
        self._reader.close()
        return self.log.read_text()


def main_with_slow_saves(args) -> int:
    """``clvo`` whose writes of a ``.tmp`` checkpoint write half the file, print ``WRITING path``, wait
    ``CLVO_TEST_SAVE_PAUSE`` seconds, then write the rest: a kill while it waits lands in the middle of
    a checkpoint write."""
    import io

    import torch

    from clvo.cli.main import main

    real = torch.save

    def save(obj, f, *a, **k):
        if not str(f).endswith(".tmp"):
            return real(obj, f, *a, **k)
        buf = io.BytesIO()
        real(obj, buf, *a, **k)
        data = buf.getvalue()
        with open(f, "wb") as fh:
            fh.write(data[: len(data) // 2])
            fh.flush()
            print("WRITING", f, flush=True)
            time.sleep(float(os.environ.get("CLVO_TEST_SAVE_PAUSE", "0")))
            fh.write(data[len(data) // 2 :])

    torch.save = save
    return main(args)


def start(target, args, log: Path, env: dict | None = None, new_session: bool = False) -> Run:
    """``target(args)`` (a module-level function, e.g. ``clvo.cli.main.main``) in a forked process;
    its stdout and stderr go to ``log``; ``new_session`` makes it the leader of a process group of its
    own, for ``os.killpg``."""
    env = {"PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1", **(env or {})}
    return Run(target, args, log, env, new_session)
