"""A finished report copied into a folder of its own (``docs/results/NAME``) that a reader can audit
without the run folders: the report and its figures, ``results.json``, every run's test trajectory
and, where ``clvo synth`` rendered the data, the ground truth each was scored against. Every file
``results.json`` names is then a path relative to it."""

import json
import os
import shutil
from pathlib import Path

INPUT_KEYS = ("ground_truth", "gps", "times")  # what an estimate is scored against: copied only when rendered


def rendered(path: Path) -> bool:
    """Whether ``path`` lies in a data set ``clvo synth`` wrote (its manifest.json a level or two up)."""
    for folder in list(path.parents)[:3]:
        try:
            return json.loads((folder / "manifest.json").read_text()).get("generator") == "clvo synth"
        except (OSError, ValueError, AttributeError):
            continue
    return False


def publish(out: str | Path, dest: str | Path) -> Path:
    """Copy ``clvo reproduce``'s report in ``out`` to ``dest`` (its runs/, figures/ and ground_truth/
    replaced). Trajectories inside ``out`` are copied with their logs; ground truth, GPS and time stamps are copied
    into ``ground_truth/`` where clvo rendered them, else named where they lie (real recordings,
    whose licences keep them out of a repository)."""
    out, dest = Path(out), Path(dest)
    results = json.loads((out / "results.json").read_text())
    dest.mkdir(parents=True, exist_ok=True)
    for sub in ("runs", "figures", "ground_truth"):
        shutil.rmtree(dest / sub, ignore_errors=True)
    copied: dict[Path, Path] = {}
    for entry in results["methods"].values():
        for seed in entry["seeds"].values():
            for s in seed["sequences"].values():
                if s.get("trajectory"):
                    name = s["trajectory"]
                    s["trajectory"] = _place(out, name, dest, dest / name, inside=True)
                    if s["trajectory"] == Path(name).as_posix():  # copied, not named where it lies
                        _copy_logs(out / name, dest / name)
                for key in INPUT_KEYS:
                    if s.get(key):
                        source = (out / s[key]).resolve()
                        target = dest / "ground_truth" / source.name if rendered(source) else None
                        if target is not None and copied.setdefault(target, source) != source:
                            raise ValueError(f"{source} and {copied[target]} would both be published as {target}")
                        s[key] = _place(out, s[key], dest, target)
    (dest / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    shutil.copyfile(out / "report.md", dest / "report.md")  # report.html holds the same with the figures inlined
    if (out / "figures").is_dir():
        shutil.copytree(out / "figures", dest / "figures")
    return dest


def _copy_logs(source: Path, target: Path) -> None:
    """The run's logs of one test sequence beside its trajectory (``NN_adapt.json``,
    ``NN_road_scale.json``, a classical run's ``NN_log.csv``), copied beside the published one."""
    for log in source.parent.glob(f"{source.stem}_*"):
        if log.suffix in (".json", ".csv"):
            shutil.copyfile(log, target.parent / log.name)


def _place(out: Path, name: str, dest: Path, target: Path | None, inside: bool = False) -> str:
    """Copy ``out / name`` to ``target`` (None: leave it where it is) and return its path relative to ``dest``."""
    source = (out / name).resolve()
    if inside and not source.is_relative_to(out.resolve()):
        target = None
    if target is None:
        return os.path.relpath(source, dest.resolve())
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, target)
    return target.relative_to(dest).as_posix()
