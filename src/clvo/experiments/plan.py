"""Typed reproduction plans, read from YAML (``configs/reproduce/*.yaml``).

A plan is the whole protocol of one table: the data (rendered when a ``synth`` section says how
and the root is missing), its train / validation / test split, the seeds, the budget common to
every learned run, and the methods (rows). Learned methods are a training config plus
overrides; classical ones name a baseline.
"""

import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

from omegaconf import OmegaConf

from ..training.config import sequence_names

TABLES = ("kitti", "path", "gps", "real")
CHECKPOINT_KINDS = ("checkpoint", "adapted", "road-scaled")  # rows that run a given model file
KINDS = ("learned", *CHECKPOINT_KINDS, "mono", "stereo", "orbslam3", "mean-motion")


@dataclass
class SynthSpec:
    """How ``clvo synth`` renders the plan's data when its root has none."""

    preset: str = "demo"
    seed: int = 0
    stereo: bool = True  # the VISO2-S-like row needs the right camera
    frames: int = 0  # 0 = the preset's
    size: str = ""  # HEIGHTxWIDTH, "" = the preset's
    sequences: list[str] = field(default_factory=list)  # [] = the preset's
    every: int = 1  # keep every k-th rendered frame (the paper takes every 6th of its 30 Hz walking data)
    # kitti, or malaga (data.test_synth only): each rendered sequence written as a Málaga extract with
    # GPS fixes of gps_noise_m metres' noise at gps_hz, then read back through clvo convert --from malaga
    layout: str = "kitti"
    gps_noise_m: float = 1.0
    gps_hz: float = 1.0  # the Malaga extracts' GPS rate


@dataclass
class PlanData:
    root: str = "runs/synth-demo"
    real: bool = False  # real recordings (KITTI) rather than rendered ones: said in the report's header
    train: list[str] = field(default_factory=list)
    val: list[str] = field(default_factory=list)
    val_from_train: float = 0.0
    test: list[str] = field(default_factory=list)
    # The test sequences' KITTI root when they are another recording (the paper's Malaga test: trained
    # on KITTI, run without fine-tuning on Malaga converted by clvo convert); "" = root. Sequences
    # there without poses/NN.txt are compared with their gps/NN.txt track instead.
    test_root: str = ""
    synth: SynthSpec | None = None
    # How the test recording is rendered when test_root lacks its sequences (the Malaga plan on rendered
    # data: layout malaga, another look than the training streets'); None: it must be converted first.
    test_synth: SynthSpec | None = None


@dataclass
class Budget:
    """What every learned run gets: ``epochs`` per curriculum stage (``--budget FACTOR`` scales
    it) and overrides applied after each method's own."""

    epochs: int = 200
    overrides: list[str] = field(default_factory=list)

    def scaled(self, factor: float) -> int:
        return max(1, round(self.epochs * factor))


@dataclass
class Method:
    name: str = ""
    # learned | checkpoint (a trained model as it is) | adapted (a checkpoint after clvo adapt on each test sequence's own
    # frames, no poses) | road-scaled (a checkpoint's poses with their lengths read off the road: clvo infer --camera-height)
    # | mono | stereo | orbslam3 | mean-motion (the training frames' mean relative pose, every frame)
    kind: str = "learned"
    config: str = ""  # learned: a clvo train config
    checkpoint: str = ""  # checkpoint, adapted, road-scaled: the model file (e.g. weights/clvo_tiny_synth.ckpt)
    overrides: list[str] = field(default_factory=list)  # learned: clvo train overrides; adapted, road-scaled: AdaptConfig fields (camera_height=1.65)
    group: str = "main"  # main, classical, reference (Table I) | ablation (its own table, Fig. 9) | alpha-sweep (Fig. 2: curriculum.alphas=[a])
    curve: str = ""  # the Fig. 9 label of an ablation row (its curriculum)
    seeds: int = 0  # run only the first this many of the plan's seeds (0 = all): for a costly figure's rows


@dataclass
class Choice:
    """A setting of the plan's rows that was chosen by looking at results: what, the value kept,
    the other values tried (``among``), and on which data. ``data`` is a KITTI root (a plan's own ``data.root`` or
    ``data.test_root``, a shared folder) or, for data that is not a folder (a replayed motion), words
    saying what it was; ``on_test`` says whether that data is this plan's test data, and may be left
    out where ``data`` is a root: it then follows from the root and the sequences."""

    what: str = ""
    chosen: str = ""
    among: list[str] = field(default_factory=list)
    data: str = ""
    sequences: list[str] = field(default_factory=list)
    methods: list[str] = field(default_factory=list)  # the rows it changes ([] = every row)
    on_test: bool | None = None
    note: str = ""


@dataclass
class Factor:
    """Two rows of the plan that differ in one thing (``factor``): the report gives the difference of
    their average errors with the seeds' spreads, and which factor moves the error most."""

    factor: str = ""
    with_: str = ""  # the row with it (``with`` in the plan file)
    without: str = ""


@dataclass
class Plan:
    name: str = ""
    description: str = ""
    data: PlanData = field(default_factory=PlanData)
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    budget: Budget = field(default_factory=Budget)
    methods: list[Method] = field(default_factory=list)
    # kitti: t_err / r_err per test sequence (Table I); path: ATE and RPE, for paths too short for
    # 100 m segments (human motion); gps: distances to a GPS track, for data without ground truth (Malaga)
    table: str = "kitti"
    paper_table: bool = False  # show the paper's Table I beside ours (the kitti plan only)
    compare: list[str] = field(default_factory=list)  # [A, B]: the report says how A's average t_err compares with B's
    choices: list[Choice] = field(default_factory=list)  # what was chosen on results, among what, on which data (the report lists them)
    factors: list[Factor] = field(default_factory=list)  # pairs of rows that differ in one thing (the report weighs each)

    def method(self, slug_or_name: str) -> Method:
        for m in self.methods:
            if slug_or_name in (m.name, slug(m.name)):
                return m
        raise ValueError(f"plan {self.name}: no method {slug_or_name!r}; it has {', '.join(slug(m.name) for m in self.methods)}")

    def seeds_of(self, method: Method) -> list[int]:
        """Classical baselines and a checkpoint as it is are deterministic: one run, whatever the
        seeds; a learned or adapted method runs the plan's seeds, or the first ``method.seeds`` of them."""
        if method.kind not in ("learned", "adapted"):
            return self.seeds[:1]
        return list(self.seeds[: method.seeds] if method.seeds else self.seeds)


def testing_root(plan: Plan, root: str | None = None) -> str:
    """Where the plan's test sequences are read: ``data.test_root``, else its data root (``root``, where
    ``--data`` gave another)."""
    return plan.data.test_root or root or plan.data.root


def _same_root(a: str, b: str) -> bool:
    return Path(a).expanduser().resolve() == Path(b).expanduser().resolve()


def derived_on_test(plan: Plan, choice: Choice, root: str | None = None) -> bool:
    """Whether ``choice.data`` is this plan's test root and its sequences meet the test sequences."""
    where = testing_root(plan, root)
    return bool(choice.data) and _same_root(choice.data, where) and bool(set(choice.sequences) & set(plan.data.test))


def choice_records(plan: Plan, root: str | None = None) -> list[dict]:
    """The plan's choices as results.json holds them, each with ``on_test`` decided: said so in the
    plan, or its data the test root and its sequences test sequences."""
    return [{**asdict(c), "on_test": bool(c.on_test) or derived_on_test(plan, c, root)} for c in plan.choices]


def slug(name: str) -> str:
    """A method's folder name: ``CL-VO (GA-CL)`` -> ``cl-vo_ga-cl``."""
    return re.sub(r"_+", "_", re.sub(r"[^a-z0-9-]+", "_", name.lower())).strip("_")


def adapt_override_problems(overrides: list[str]) -> list[str]:
    from ..adaptation.config import AdaptConfig

    fields = AdaptConfig.__dataclass_fields__
    bad = [o for o in overrides if "=" not in o or o.split("=", 1)[0] not in fields]
    return [f"overrides {bad} are not KEY=VALUE of clvo adapt's settings ({', '.join(fields)})"] if bad else []


def load_plan(path: str | Path) -> Plan:
    """A plan file, checked: an unknown key, a wrong type, a method of unknown kind, repeated
    names or a test sequence that also trains or validates is a ValueError naming the file."""
    from omegaconf.errors import OmegaConfBaseException

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such plan (the plans are configs/reproduce/*.yaml)")
    try:
        raw = OmegaConf.load(path)
        for f in raw.get("factors") or []:
            if "with" in f:  # a Python keyword: the dataclass field is with_
                f["with_"] = f.pop("with")
        plan: Plan = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(Plan), raw))
    except OmegaConfBaseException as exc:
        key = getattr(exc, "full_key", None)
        raise ValueError(f"plan {path}{', key ' + str(key) if key else ''}: {str(exc).splitlines()[0]}") from None
    d = plan.data
    d.train, d.val, d.test = (sequence_names(x) for x in (d.train, d.val, d.test))
    if d.synth is not None:
        d.synth.sequences = sequence_names(d.synth.sequences)
    if d.test_synth is not None:
        d.test_synth.sequences = sequence_names(d.test_synth.sequences) or list(d.test)
    plan.name = plan.name or path.stem
    problems = []
    if not d.test:
        problems.append("data.test is empty")
    if not d.test_root and set(d.test) & set(d.train + d.val):
        problems.append(f"test sequences {sorted(set(d.test) & set(d.train + d.val))} also train or validate")
    if d.synth is not None and d.synth.layout != "kitti":
        problems.append(f"data.synth.layout must be kitti (the training data are read in the KITTI layout), got {d.synth.layout!r}")
    if d.test_synth is not None:
        if not d.test_root:
            problems.append("data.test_synth renders the test recording into data.test_root, which is not set")
        if d.test_synth.layout not in ("kitti", "malaga"):
            problems.append(f"data.test_synth.layout must be kitti or malaga, got {d.test_synth.layout!r}")
        if d.test_synth.layout == "malaga" and not d.test_synth.stereo:
            problems.append("data.test_synth: a Malaga extract is stereo; set stereo: true")
        if d.test_synth.layout == "malaga" and not (d.test_synth.gps_hz > 0 and d.test_synth.gps_noise_m >= 0):
            problems.append(f"data.test_synth: gps_hz must be positive and gps_noise_m not negative, got {d.test_synth.gps_hz:g} and "
                            f"{d.test_synth.gps_noise_m:g}")
        if set(d.test) - set(d.test_synth.sequences):
            problems.append(f"data.test_synth renders {d.test_synth.sequences}, not the test sequences {sorted(set(d.test) - set(d.test_synth.sequences))}")
    if plan.table not in TABLES:
        problems.append(f"table must be one of {', '.join(TABLES)}, got {plan.table!r}")
    names = [slug(m.name) for m in plan.methods]
    if not names:
        problems.append("no methods")
    if len(set(names)) != len(names):
        problems.append(f"method names repeat: {names}")
    for m in plan.methods:
        if m.kind not in KINDS:
            problems.append(f"method {m.name!r}: kind must be one of {KINDS}, got {m.kind!r}")
        if m.seeds < 0:
            problems.append(f"method {m.name!r}: seeds must be 0 (all) or a count, got {m.seeds}")
        if m.kind == "learned" and not m.config:
            problems.append(f"method {m.name!r}: a learned method needs a config")
        if m.kind in CHECKPOINT_KINDS and not m.checkpoint:
            problems.append(f"method {m.name!r}: a {m.kind} method needs a checkpoint")
        if m.kind in ("adapted", "road-scaled"):
            problems += [f"method {m.name!r}: {p}" for p in adapt_override_problems(m.overrides)]
    known = {m.name for m in plan.methods}
    if [c for c in plan.compare if c not in known] or len(plan.compare) not in (0, 2):
        problems.append(f"compare must name two of the methods, got {plan.compare}")
    for f in plan.factors:
        if not f.factor or [n for n in (f.with_, f.without) if n not in known] or f.with_ == f.without:
            problems.append(f"factor {f.factor!r}: needs a name and two different methods of the plan (with, without), got {f.with_!r}, {f.without!r}")
    if not plan.seeds:
        problems.append("no seeds")
    for c in plan.choices:
        c.sequences = sequence_names(c.sequences)
        label = f"choice {c.what!r}"
        if not (c.what and c.chosen and c.data):
            problems.append(f"{label}: what, chosen and data are needed")
        if [n for n in c.methods if n not in known]:
            problems.append(f"{label}: methods {[n for n in c.methods if n not in known]} are not rows of the plan")
        if c.on_test is False and derived_on_test(plan, c):
            problems.append(f"{label}: on_test is false, but {c.data} {' '.join(c.sequences)} is the test data")
    if problems:
        raise ValueError(f"plan {path}: " + "; ".join(problems))
    return plan
