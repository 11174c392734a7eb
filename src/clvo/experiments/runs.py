"""The runs of a plan, ``DIR/runs/METHOD/seedK/``, and the configuration each is given.

``plan_runs`` lists them; ``run_config`` is a learned run's ``clvo train`` configuration and
``config_changes`` what differs from the one it started under; ``reference_files`` what each test
sequence is measured against. ``experiments.execute`` runs them.
"""

from dataclasses import dataclass
from pathlib import Path

from .plan import Method, Plan, slug


@dataclass
class Run:
    method: Method
    seed: int
    dir: Path

    @property
    def label(self) -> str:
        return f"{self.method.name} seed {self.seed}"

    @property
    def key(self) -> str:
        return f"{slug(self.method.name)}/seed{self.seed}"

    @property
    def done_file(self) -> Path:
        return self.dir / "done.json"

    @property
    def not_run_file(self) -> Path:
        return self.dir / "not_run.json"

    def finished(self) -> bool:
        return self.done_file.is_file()


def plan_runs(plan: Plan, out: str | Path, only: list[str] | None = None) -> list[Run]:
    """Every run of the plan, method by method; ``only`` keeps those named ``METHOD`` or
    ``METHOD/seedK`` (method names or their folder slugs)."""
    runs = [Run(m, s, Path(out) / "runs" / slug(m.name) / f"seed{s}") for m in plan.methods for s in plan.seeds_of(m)]
    if not only:
        return runs
    keep = []
    for sel in only:
        name, _, seed = sel.partition("/")
        m = plan.method(name)
        chosen = [r for r in runs if r.method is m and (not seed or f"seed{r.seed}" == seed or str(r.seed) == seed)]
        if not chosen:
            raise ValueError(f"--only {sel}: no such run in plan {plan.name} (seeds {plan.seeds_of(m)})")
        keep += [r for r in chosen if r not in keep]
    return keep


def resolve(path: str, plan_file: Path) -> str:
    """A config or weights path as given (from the working folder), else beside the plan's
    repository (``configs/reproduce/x.yaml`` -> the folder holding ``configs/``)."""
    if not path or Path(path).exists():
        return path
    for base in (plan_file.parent, plan_file.parent.parent.parent):
        if (base / path).exists():
            return str(base / path)
    return path


def train_overrides(plan: Plan, run: Run, root: str, factor: float, progress: bool) -> list[str]:
    """``clvo train`` overrides of a learned run. Test sequences of another recording (``test_root``,
    Malaga after KITTI) are not this root's, so the training config names none: their names may
    well be training names here."""
    d = plan.data
    seqs = lambda names: "[" + ",".join(f'"{n}"' for n in names) + "]"
    return [*run.method.overrides, f"data.root={root}", f"data.train={seqs(d.train)}", f"data.val={seqs(d.val)}",
            f"data.val_from_train={d.val_from_train}", f"data.test={seqs([] if d.test_root else d.test)}", *plan.budget.overrides,
            f"curriculum.max_epochs={plan.budget.scaled(factor)}", f"seed={run.seed}", f"out={run.dir}", f"progress={str(progress).lower()}"]


def run_config(plan: Plan, plan_file: Path, run: Run, root: str, factor: float = 1.0, progress: bool = True):
    """The training configuration the plan gives a learned run."""
    from ..training.config import load_config

    cfg = load_config(resolve(run.method.config, plan_file), train_overrides(plan, run, root, factor, progress))
    cfg.flownet2_css = resolve(cfg.flownet2_css, plan_file)
    cfg.flownet_s = resolve(cfg.flownet_s, plan_file)
    return cfg


# Settings that change where or how fast a run goes, not what it learns.
HOW_NOT_WHAT = {"progress", "out", "accelerator", "devices", "strategy", "num_nodes", "audit", "data.num_workers", "data.cache_dir",
                "model.grad_checkpoint", "model.corr_impl"}


def config_changes(plan: Plan, plan_file: Path, run: Run, root: str, factor: float = 1.0) -> dict[str, tuple]:
    """``{key: (trained with, the plan now)}`` for a learned run that started training under other
    settings than the plan (with this ``--budget`` and ``--data``) now gives; empty when they agree
    or the run has not started. Reusing such a run would report numbers of a budget or split the
    report does not state."""
    import yaml
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from ..training.config import TrainConfig

    saved = run.dir / "config.yaml"
    if run.method.kind != "learned" or not saved.is_file():
        return {}
    was = yaml.safe_load(saved.read_text()) or {}
    try:  # a setting added to clvo after the run was made counts as its default
        was = OmegaConf.to_container(OmegaConf.merge(OmegaConf.structured(TrainConfig), was))
    except OmegaConfBaseException:  # a setting clvo no longer has: compare as saved
        pass
    was = _flat(was)
    now = _flat(OmegaConf.to_container(OmegaConf.structured(run_config(plan, plan_file, run, root, factor))))
    changes = {}
    for key in sorted(set(was) | set(now)):
        a, b = was.get(key), now.get(key)
        if key in HOW_NOT_WHAT or a == b or (key in ("data.root", "flownet2_css", "flownet_s") and a and b and Path(a).resolve() == Path(b).resolve()):
            continue
        changes[key] = (a, b)
    return changes


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def reference_files(test_root: str, names) -> dict[str, dict[str, str]]:
    """What each test sequence is measured against: ``poses/NN.txt`` (ground truth), else
    ``gps/NN.txt`` with the sequence's ``times.txt`` (data without ground truth)."""
    root = Path(test_root)
    out = {"ground_truth": {}, "gps": {}, "times": {}}
    for n in names:
        gt, gps = root / "poses" / f"{n}.txt", root / "gps" / f"{n}.txt"
        if gt.is_file():
            out["ground_truth"][n] = str(gt.resolve())
        elif gps.is_file():
            out["gps"][n] = str(gps.resolve())
            out["times"][n] = str((root / "sequences" / n / "times.txt").resolve())
        else:
            raise FileNotFoundError(f"{root}: sequence {n} has neither poses/{n}.txt (ground truth) nor gps/{n}.txt to be measured against")
    return out
