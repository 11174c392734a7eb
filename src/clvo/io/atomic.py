"""Files written whole or not at all: a temporary beside the target, then a rename (torch is
imported only by the call that saves with it)."""

import os
from pathlib import Path


def atomic_torch_save(obj, path: str | Path) -> Path:
    """``torch.save`` to a temporary file, then rename: a kill never leaves a half-written file,
    and a failed write (a full disk) leaves the previous file as it was and says so."""
    import torch

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")  # its own: the ranks of a DDP run may save one file at once
    try:
        torch.save(obj, tmp)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        kept = "the previous one is intact" if path.exists() else "there was none before"
        raise OSError(exc.errno, f"could not be written ({exc.strerror or exc}); {kept}. Free space, then resume with --resume",
                      str(path)) from None
    tmp.replace(path)
    return path


def remove_stale_temporaries(folder: str | Path) -> list[Path]:
    """``*.tmp`` files a kill left in the middle of a write (never read: the renamed file is)."""
    stale = sorted(Path(folder).glob("*.tmp")) if Path(folder).is_dir() else []
    for p in stale:
        p.unlink()
    return stale
