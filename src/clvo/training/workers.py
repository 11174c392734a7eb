"""DataLoader workers that end with the process that started them.

torch's workers watch their parent every few seconds, but one forked in the instant its parent is
killed takes the orphaned state for its own and lives on (holding the parent's output pipes, so a
caller waiting on them waits for ever). Each worker asks the kernel for SIGKILL when its parent
dies (Linux's PR_SET_PDEATHSIG), and ends at once where the parent is already gone; then it seeds
its generators as Lightning's own worker_init_fn would (``seed_everything(workers=True)``), which a
DataLoader with a worker_init_fn of its own no longer gets."""

import os
import signal
import sys

PR_SET_PDEATHSIG = 1


class WorkerInit:
    """A DataLoader's ``worker_init_fn`` for workers of the process ``parent`` (picklable)."""

    def __init__(self, parent: int | None = None):
        self.parent = os.getpid() if parent is None else parent

    def __call__(self, worker_id: int) -> None:
        die_with_parent(self.parent)
        if os.environ.get("PL_SEED_WORKERS") == "1":
            from lightning.fabric.utilities.seed import pl_worker_init_function

            pl_worker_init_function(worker_id)


def die_with_parent(parent: int) -> None:
    """SIGKILL this process when its parent ends (Linux), and end it now if ``parent`` is not its
    parent any more (it died before the request was made)."""
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)
