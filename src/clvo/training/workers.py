"""DataLoader workers that end with the process that started them.

torch's workers watch their parent every few seconds, but one forked in the instant its parent is
killed takes the orphaned state for its own and lives on (holding the parent's output pipes, so a
caller waiting on them waits for ever), and under the forkserver start method they watch the fork
server, which outlives the trainer while any worker lives. A worker forked or spawned by the trainer
asks the kernel for SIGKILL when the trainer ends (Linux's PR_SET_PDEATHSIG; the request is the
forking thread's, and Lightning iterates its loaders in the main thread) and ends at once where it
was re-parented already; one started by a fork server watches the trainer's end of the pipe it was
started through. Then it seeds its generators as Lightning's own worker_init_fn would
(``seed_everything(workers=True)``), which a DataLoader with a worker_init_fn of its own no longer
gets."""

import multiprocessing
import os
import signal
import sys
import threading

PR_SET_PDEATHSIG = 1


class WorkerInit:
    """A DataLoader's ``worker_init_fn`` (picklable). Lightning's seeding takes the global rank of
    the process that starts the workers: the one that pickled this object for a spawned worker, the
    forked worker's own copy of the rank otherwise."""

    def __init__(self):
        self.rank = None

    def __getstate__(self):
        from lightning.fabric.utilities.rank_zero import rank_zero_only

        return {"rank": (os.getpid(), getattr(rank_zero_only, "rank", 0))}

    def __setstate__(self, state):
        self.rank = state["rank"]

    def __call__(self, worker_id: int) -> None:
        end_with_parent()
        if os.environ.get("PL_SEED_WORKERS") == "1":
            from lightning.fabric.utilities.seed import pl_worker_init_function

            parent = multiprocessing.parent_process()
            rank = self.rank[1] if self.rank and parent is not None and self.rank[0] == parent.pid else None
            pl_worker_init_function(worker_id, rank=rank)


def end_with_parent() -> None:
    """End this process when the process that started it (multiprocessing's parent) ends, and now if
    it has ended already."""
    parent = multiprocessing.parent_process()
    if parent is None:
        return
    if os.getppid() == parent.pid:
        if sys.platform.startswith("linux"):
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
            if os.getppid() != parent.pid:
                os._exit(1)
        return
    if not from_fork_server(os.getppid()):
        os._exit(1)  # re-parented: the parent is gone
    threading.Thread(target=_exit_when_ready, args=(parent.sentinel,), daemon=True, name="end-with-parent").start()


def from_fork_server(pid: int) -> bool:
    """Whether process ``pid`` is a multiprocessing fork server (Linux; elsewhere taken to be one)."""
    if not sys.platform.startswith("linux"):
        return True
    try:
        return b"multiprocessing.forkserver" in open(f"/proc/{pid}/cmdline", "rb").read()
    except FileNotFoundError:
        return False
    except OSError:
        return True


def _exit_when_ready(sentinel) -> None:
    from multiprocessing.connection import wait

    wait([sentinel])
    os._exit(1)
