"""What a command does with an earlier run's results in its ``--out``: it refuses them, naming the
file, before any work is done, unless ``--overwrite`` says to replace them."""

from pathlib import Path


def add_overwrite(p, what: str = "results") -> None:
    p.add_argument("--overwrite", action="store_true", help=f"replace {what} an earlier run left in --out")


def refuse_earlier(paths, overwrite: bool) -> None:
    """Raises ``FileExistsError`` for the first of ``paths`` that exists, unless ``overwrite``."""
    earlier = [Path(p) for p in paths if Path(p).exists()]
    if earlier and not overwrite:
        raise FileExistsError(f"{earlier[0]} holds an earlier result; pass --overwrite to replace it, or choose another --out")


def check_out(out, receives: str) -> None:
    """An ``--out`` that exists must be a folder: said before any work is done."""
    if out and Path(out).exists() and not Path(out).is_dir():
        raise FileExistsError(f"{out} is a file; --out must be a folder (it receives {receives})")
