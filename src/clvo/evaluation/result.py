"""One evaluation as a file, as evo's ``--save_results``: the metrics (``metrics.json``'s layout)
and the arrays behind them (the poses as evaluated, the per-frame ATE, the devkit's segments), so
that results are compared and plotted later without the trajectory files (``clvo compare``).

A ``result.zip`` holds ``metrics.json``, ``info.json`` (what was evaluated, by which clvo) and one
``.npy`` per array under ``arrays/NAME/``; plain zip and numpy, readable without clvo."""

import io
import json
import zipfile
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from .kitti_devkit import SegmentErrors

POSE_ARRAYS = ("gt", "est", "ate_errors")


@dataclass
class Result:
    """``metrics`` as :func:`report.evaluate_sequences` returns them; ``arrays[name]`` holds the
    (N, 4, 4) ``gt`` and ``est`` as evaluated (aligned where asked), the (N,) ``ate_errors`` and
    the ``segments``; ``info`` says what was evaluated (labels, file names, versions)."""

    metrics: dict
    arrays: dict[str, dict]
    info: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        return str(self.info.get("label", "estimate"))

    def save(self, path: str | Path) -> Path:
        """Written to a temporary file and renamed, so a reader never finds half a result; ``info``
        gains the version of clvo that wrote it."""
        from .. import __version__

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.partial")
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("metrics.json", json.dumps(self.metrics, indent=1) + "\n")
            zf.writestr("info.json", json.dumps({**self.info, "clvo": __version__}, indent=1) + "\n")
            for name, a in self.arrays.items():
                for key in POSE_ARRAYS:
                    _write_array(zf, f"arrays/{name}/{key}.npy", a[key])
                for f in fields(SegmentErrors):
                    _write_array(zf, f"arrays/{name}/segments/{f.name}.npy", getattr(a["segments"], f.name))
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Result":
        """A ``result.zip``; anything else is a FormatError naming the file."""
        from ..io import FormatError

        path = Path(path)
        if not path.is_file():
            raise FormatError(path, None, "no such result file (clvo metrics --out writes result.zip)")
        try:
            with zipfile.ZipFile(path) as zf:
                names = set(zf.namelist())
                if "metrics.json" not in names:
                    raise FormatError(path, None, "holds no metrics.json: not a clvo result.zip")
                metrics = json.loads(zf.read("metrics.json"))
                info = json.loads(zf.read("info.json")) if "info.json" in names else {}
                arrays = {}
                for name in metrics.get("sequences", {}):
                    a = {key: _read_array(zf, f"arrays/{name}/{key}.npy") for key in POSE_ARRAYS}
                    a["segments"] = SegmentErrors(**{f.name: _read_array(zf, f"arrays/{name}/segments/{f.name}.npy") for f in fields(SegmentErrors)})
                    arrays[name] = a
        except (zipfile.BadZipFile, KeyError, ValueError) as exc:
            if isinstance(exc, FormatError):
                raise
            raise FormatError(path, None, f"is not a readable clvo result.zip ({exc})") from None
        return cls(metrics, arrays, info)


def _write_array(zf: zipfile.ZipFile, name: str, array: np.ndarray) -> None:
    buf = io.BytesIO()
    np.save(buf, np.asarray(array), allow_pickle=False)
    zf.writestr(name, buf.getvalue())


def _read_array(zf: zipfile.ZipFile, name: str) -> np.ndarray:
    return np.load(io.BytesIO(zf.read(name)), allow_pickle=False)
