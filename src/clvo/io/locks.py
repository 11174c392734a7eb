"""An exclusive advisory lock on a file holding its owner's pid, released when the process ends
however it ends (a kill leaves nothing to clean up)."""

import fcntl
import os
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def pid_lock(path: Path, refused: Callable[[str], Exception]):
    """Hold ``path`` for this process; if another holds it, raise ``refused(its pid or '?')``."""
    with open(path, "a+") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            raise refused(fh.read().strip() or "?") from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        yield
