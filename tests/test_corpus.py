"""The bad-input corpus (tests/corpus/README.md): plausible mistakes and broken files for every
reader and command. Each case: non-zero exit, one message naming the file (and line) and what to
do, no traceback, nothing written or overwritten."""

import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from clvo.cli.helpformat import no_default
from clvo.cli.main import main
from clvo.models import build_model, model_config
from clvo.synth import SynthConfig, generate_dataset
from clvo.training.config import TrainConfig

EYE = "1 0 0 0 0 1 0 0 0 0 1 0"


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """A tiny stereo root (two sequences of 12 frames) and a checkpoint as clvo train writes it."""
    d = tmp_path_factory.mktemp("corpus_base")
    generate_dataset(d / "root", SynthConfig(sequences=["00", "01"], frames=12, height=64, width=192, seed=4, stereo=True), progress=False)
    torch.manual_seed(0)
    cfg = TrainConfig()
    cfg.model = model_config("deepvo", "tiny")
    model = build_model(cfg.model)
    torch.save({"state_dict": {f"model.{k}": v for k, v in model.state_dict().items()},
                "clvo": {"config": OmegaConf.to_container(OmegaConf.structured(cfg)), "normalizer": {"mean": [0.4] * 3, "std": None},
                         "curriculum": {}}}, d / "m.ckpt")
    return d


def snapshot(folder: Path) -> dict:
    """Every file and folder with its size and time; complete frame caches (``cache/*.npy``) are
    not outputs and may appear, but no half-written file may stay behind."""
    snap = {}
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder)
        if rel.parts[0] == "cache" and (p.is_dir() or (p.suffix == ".npy" and ".tmp" not in p.name)):
            continue
        snap[str(rel)] = (p.stat().st_size, p.stat().st_mtime_ns)
    return snap


def poses_file(path: Path, lines: list[str]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def copy_root(base: Path, w: Path) -> Path:
    shutil.copytree(base / "root", w / "root")
    return w / "root"


def train_args(root: Path, w: Path, *extra) -> list[str]:
    return ["train", "--config", "configs/deepvo_demo.yaml", f"data.root={root}", 'data.train=["00"]', 'data.val=["01"]', "data.test=[]",
            f"data.cache_dir={w / 'cache'}", f"out={w / 'run'}", "data.per_sequence=2", "data.batch_size=2", "data.min_len=3", "data.max_len=4",
            "data.val_len=5", "accelerator=cpu", "devices=1", "progress=false", *extra]


# Each case: (id, build(base, w) -> argv, the words the message must hold). ``w`` is an empty folder
# the case may fill; nothing in it may change when the command runs.
def _kitti_pair(w, est_lines, gt_lines=None):
    gt = poses_file(w / "gt.txt", gt_lines or [EYE] * 3)
    est = poses_file(w / "est.txt", est_lines)
    return ["metrics", "--gt", str(gt), "--est", str(est)]


def _metrics_out_file(b, w):
    (w / "o").write_text("x")
    return _kitti_pair(w, [EYE] * 3) + ["--out", str(w / "o")]


def _tum_as_kitti(b, w):
    return _kitti_pair(w, ["0.0 0 0 0 0 0 0 1", "0.1 0 0 0 0 0 0 1", "0.2 0 0 0 0 0 0 1"])


def _seqs_suggest(b, w):
    poses_file(w / "gt" / "09.txt", [EYE] * 3)
    poses_file(w / "est" / "09.txt", [EYE] * 3)
    return ["metrics", "--gt", str(w / "gt"), "--est", str(w / "est"), "--seqs", "9"]


def _rgb(b, w, frames=3, size=(48, 64)):
    folder = w / "imgs"
    folder.mkdir()
    for i in range(frames):
        cv2.imwrite(str(folder / f"{i:06d}.png"), np.full(size + (3,), 40 * i, np.uint8))
    return folder


def _broken_png(b, w, truncate=True):
    root = copy_root(b, w)
    f = root / "sequences" / "00" / "image_2" / "000005.png"
    f.write_bytes(f.read_bytes()[: 60] if truncate else b"")
    return train_args(root, w)


def _seq_edit(edit):
    def build(b, w):
        root = copy_root(b, w)
        edit(root)
        return train_args(root, w)
    return build


def _mixed_sizes(root):
    cv2.imwrite(str(root / "sequences" / "00" / "image_2" / "000003.png"), np.zeros((70, 200, 3), np.uint8))


def _short_sequence(root):
    for p in sorted((root / "sequences" / "00" / "image_2").glob("*.png"))[3:]:
        p.unlink()
    lines = (root / "poses" / "00.txt").read_text().splitlines()[:3]
    (root / "poses" / "00.txt").write_text("\n".join(lines) + "\n")


def _empty_sequence(root):
    for p in (root / "sequences" / "00" / "image_2").glob("*.png"):
        p.unlink()


def _missing_middle_frame(root):
    (root / "sequences" / "00" / "image_2" / "000006.png").unlink()


def _calib_without_p2(b, w):
    root = copy_root(b, w)
    calib = root / "sequences" / "00" / "calib.txt"
    calib.write_text("".join(ln + "\n" for ln in calib.read_text().splitlines() if not ln.startswith("P2")))
    return ["baseline", "mono", "--data", str(root), "--sequences", "00", "--out", str(w / "mono")]


def _checkpoint(content):
    def build(b, w):
        f = w / "bad.ckpt"
        if callable(content):
            content(b, f)
        else:
            f.write_bytes(content)
        return ["infer", "--checkpoint", str(f), "--images", str(b / "root" / "sequences" / "00" / "image_2"), "--out", str(w / "t.txt")]
    return build


def _truncated_ckpt(b, f):
    f.write_bytes((b / "m.ckpt").read_bytes()[:5000])


def _other_size_ckpt(b, f):
    cfg = TrainConfig()
    cfg.model = model_config("deepvo", "tiny")
    ck = torch.load(b / "m.ckpt", weights_only=False)
    cfg.model.lstm_hidden = 32
    ck["clvo"]["config"] = OmegaConf.to_container(OmegaConf.structured(cfg))
    torch.save(ck, f)


def _flownet_as_clvo(b, f):
    shutil.copy("weights/flownet2css_tiny_synth.pth.tar", f)


def _baseline_existing_out(b, w):
    (w / "mono").mkdir()
    (w / "mono" / "00.txt").write_text("earlier result\n")
    return ["baseline", "mono", "--data", str(b / "root"), "--sequences", "00", "--out", str(w / "mono")]


def _stereo_without_right(b, w):
    root = copy_root(b, w)
    shutil.rmtree(root / "sequences" / "00" / "image_3")
    return ["baseline", "stereo", "--data", str(root), "--sequences", "00", "--out", str(w / "s")]


def _plan(text):
    def build(b, w):
        (w / "p.yaml").write_text(text)
        return ["reproduce", "--plan", str(w / "p.yaml"), "--out", str(w / "out")]
    return build


CASES = [
    # metrics: trajectory files
    ("pose file with a header line", lambda b, w: _kitti_pair(w, ["r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz", EYE, EYE]), ["est.txt:1", "not a number"]),
    ("pose file with 11 columns", lambda b, w: _kitti_pair(w, [EYE, "1 0 0 0 0 1 0 0 0 0 1", EYE]), ["est.txt:2", "found 11"]),
    ("pose file with 14 columns", lambda b, w: _kitti_pair(w, [EYE + " 0 0"] * 3), ["est.txt:1", "found 14"]),
    ("pose file with commas", lambda b, w: _kitti_pair(w, [EYE.replace(" ", ",")] * 3), ["est.txt:1", "comma"]),
    ("pose file with NaN", lambda b, w: _kitti_pair(w, [EYE, EYE.replace("1 0 0 0 0 1 0 0", "1 0 0 nan 0 1 0 0", 1), EYE]), ["est.txt:2", "not finite"]),
    ("pose file with inf", lambda b, w: _kitti_pair(w, [EYE, EYE, "1 0 0 inf 0 1 0 0 0 0 1 0"]), ["est.txt:3", "not finite"]),
    ("non-orthonormal rotation", lambda b, w: _kitti_pair(w, [EYE, "1 0.5 0 0 0 1 0 0 0 0 1 0", EYE]), ["est.txt:2", "not a rotation"]),
    ("estimate one pose short of the ground truth", lambda b, w: _kitti_pair(w, [EYE] * 2), ["gt.txt", "est.txt"]),
    ("zero-byte pose file", lambda b, w: _kitti_pair(w, []), ["est.txt", "no data lines"]),
    ("TUM file read as KITTI", _tum_as_kitti, ["est.txt:1", "--format tum"]),
    ("--seqs 9 where 09 exists", _seqs_suggest, ["09"]),
    ("metrics --out is a file", _metrics_out_file, ["o", "is a file"]),
    ("TUM stamps going backwards", lambda b, w: ["metrics", "--format", "tum", "--gt", str(poses_file(w / "g.txt", ["0 0 0 0 0 0 0 1", "1 0 0 0 0 0 0 1"])),
                                                 "--est", str(poses_file(w / "e.txt", ["1 0 0 0 0 0 0 1", "0.5 0 0 0 0 0 0 1"]))],
     ["e.txt:2", "must not decrease"]),
    ("metrics --max-diff -1", lambda b, w: _kitti_pair(w, [EYE] * 3) + ["--max-diff", "-1"], ["--max-diff"]),
    ("metrics: two --seqs for single files", lambda b, w: _kitti_pair(w, [EYE] * 3) + ["--seqs", "00", "01"], ["--seqs", "folder"]),
    ("missing ground-truth file", lambda b, w: ["metrics", "--gt", str(w / "none.txt"), "--est", str(poses_file(w / "e.txt", [EYE]))], ["none.txt"]),
    # synth
    ("synth --frames 0", lambda b, w: ["synth", "--out", str(w / "s"), "--frames", "0"], ["--frames"]),
    ("synth --frames -5", lambda b, w: ["synth", "--out", str(w / "s"), "--frames", "-5"], ["--frames"]),
    ("synth --sequences abc", lambda b, w: ["synth", "--out", str(w / "s"), "--sequences", "abc"], ["--sequences", "abc"]),
    ("synth --out an existing file", lambda b, w: (w / "f").write_text("x") and ["synth", "--out", str(w / "f"), "--frames", "3"], ["f", "is a file"]),
    ("synth --workers 0", lambda b, w: ["synth", "--out", str(w / "s"), "--workers", "0"], ["--workers"]),
    ("synth --vignetting -3", lambda b, w: ["synth", "--out", str(w / "s"), "--vignetting", "-3"], ["--vignetting"]),
    ("synth --size not multiples of 64", lambda b, w: ["synth", "--out", str(w / "s"), "--size", "100x100"], ["64"]),
    ("synth replay of a missing pose file", lambda b, w: ["synth", "--out", str(w / "s"), "--motion", f"replay:{w / 'no.txt'}"], ["no.txt"]),
    # train
    ("config with an unknown key", lambda b, w: train_args(b / "root", w, "data.batchsize=2"), ["batchsize"]),
    ("config value of a wrong type", lambda b, w: train_args(b / "root", w, "data.batch_size=abc"), ["batch_size"]),
    ("config with a YAML syntax error", lambda b, w: (w / "c.yaml").write_text("model:\n  name: [clvo\n") and ["train", "--config", str(w / "c.yaml")],
     ["c.yaml", "line 3", "yaml syntax"]),
    ("override with a YAML syntax error", lambda b, w: train_args(b / "root", w, "data.train=[00,01"), ["data.train=[00,01", "not valid yaml"]),
    ("config file missing", lambda b, w: ["train", "--config", str(w / "none.yaml")], ["none.yaml"]),
    ("training sequence missing", lambda b, w: train_args(b / "root", w, 'data.train=["05"]'), ["05"]),
    ("truncated PNG in a training sequence", _broken_png, ["000005.png", "decoded"]),
    ("zero-byte PNG in a training sequence", lambda b, w: _broken_png(b, w, truncate=False), ["000005.png", "decoded"]),
    ("images of mixed sizes", _seq_edit(_mixed_sizes), ["000003.png", "192x64"]),
    ("sequence shorter than the curriculum window", _seq_edit(_short_sequence), ["00", "frames"]),
    ("empty sequence", _seq_edit(_empty_sequence), ["image_2", "no .png"]),
    ("frame missing in the middle", _seq_edit(_missing_middle_frame), ["00.txt", "11 images"]),
    ("train out= a file", lambda b, w: (w / "f").write_text("x") and train_args(b / "root", w, f"out={w / 'f'}"), ["f", "is a file"]),
    # eval, infer: checkpoints
    ("zero-byte checkpoint", _checkpoint(b""), ["bad.ckpt", "empty"]),
    ("truncated checkpoint", _checkpoint(_truncated_ckpt), ["bad.ckpt", "truncated"]),
    ("checkpoint of another size", _checkpoint(_other_size_ckpt), ["bad.ckpt", "another model or size"]),
    ("FlowNet2 weights given as a clvo checkpoint", _checkpoint(_flownet_as_clvo), ["bad.ckpt", "not a clvo training checkpoint"]),
    ("eval on a sequence that is not there", lambda b, w: ["eval", "--checkpoint", str(b / "m.ckpt"), "--data", str(b / "root"), "--sequences", "07",
                                                          "--out", str(w / "e")], ["07"]),
    ("infer on a broken video", lambda b, w: (w / "v.mp4").write_bytes(b"\0" * 64) and ["infer", "--checkpoint", str(b / "m.ckpt"), "--video", str(w / "v.mp4"),
                                                                                         "--out", str(w / "t.txt")], ["v.mp4", "video"]),
    # baseline
    ("baseline --camera-height -1.65", lambda b, w: ["baseline", "mono", "--data", str(b / "root"), "--sequences", "00", "--out", str(w / "m"),
                                                    "--camera-height", "-1.65"], ["--camera-height"]),
    ("baseline up to scale with the ground truth's scale", lambda b, w: ["baseline", "mono", "--data", str(b / "root"), "--sequences", "00",
                                                                         "--out", str(w / "m"), "--camera-height", "none", "--scale", "gt"],
     ["--camera-height none", "--scale gt"]),
    ("baseline into an earlier result", _baseline_existing_out, ["00.txt", "--overwrite"]),
    ("calib without P2", _calib_without_p2, ["calib.txt", "P2"]),
    ("stereo without a right camera", _stereo_without_right, ["image_3"]),
    # adapt
    ("adapt a DeepVO checkpoint", lambda b, w: ["adapt", "--checkpoint", str(b / "m.ckpt"), "--from", "kitti", str(b / "root" / "sequences" / "00"),
                                                "--out", str(w / "a"), "--no-progress"], ["CL-VO", "DeepVO"]),
    ("adapt with a camera height that is not a number", lambda b, w: ["adapt", "--checkpoint", str(b / "m.ckpt"), "--from", "kitti",
                                                                       str(b / "root" / "sequences" / "00"), "--out", str(w / "a"),
                                                                       "--camera-height", "tall"], ["--camera-height", "tall"]),
    # pretrain-flow, flow-eval
    ("pretrain-flow override with a YAML syntax error", lambda b, w: ["pretrain-flow", "--config", "configs/flownet2_tiny_synth.yaml", "batch_size=[8"],
     ["batch_size=[8", "not valid yaml"]),
    ("pretrain-flow config with an unknown key", lambda b, w: ["pretrain-flow", "--config", "configs/flownet2_tiny_synth.yaml", "sizee=tiny"], ["sizee"]),
    ("pretrain-flow on data without flow", lambda b, w: ["pretrain-flow", "--config", "configs/flownet2_tiny_synth.yaml", f"data.root={b / 'root'}",
                                                        f"out={w / 'f'}"], ["flow"]),
    ("flow-eval on a truncated checkpoint", lambda b, w: (w / "c.pth.tar").write_bytes(b"PK\x03\x04") and ["flow-eval", "--checkpoint", str(w / "c.pth.tar"),
                                                         "--data", str(b / "root"), "--sequences", "00", "--out", str(w / "fe")], ["c.pth.tar"]),
    ("flow-eval on a clvo VO checkpoint", lambda b, w: ["flow-eval", "--checkpoint", str(b / "m.ckpt"), "--data", str(b / "root"), "--sequences", "00",
                                                        "--out", str(w / "fe")], ["m.ckpt", "clvo VO checkpoint"]),
    ("flow-eval on data without flow", lambda b, w: ["flow-eval", "--data", str(b / "root"), "--sequences", "00", "--out", str(w / "fe")], ["flow"]),
    # an earlier run's results are refused without --overwrite, before any work
    ("infer over an earlier trajectory file", lambda b, w: (w / "t.txt").write_text("x\n") and [
        "infer", "--checkpoint", str(b / "m.ckpt"), "--from", "kitti", str(b / "root" / "sequences" / "00"), "--out", str(w / "t.txt")],
     ["t.txt", "earlier result", "--overwrite"]),
    ("eval into a folder holding earlier metrics", lambda b, w: ((w / "ev").mkdir() or (w / "ev" / "metrics.json").write_text("{}")) and [
        "eval", "--checkpoint", str(b / "m.ckpt"), "--data", str(b / "root"), "--sequences", "00", "--out", str(w / "ev")],
     ["metrics.json", "earlier result", "--overwrite"]),
    ("flow-eval into a folder holding earlier flow metrics", lambda b, w: ((w / "fe").mkdir() or (w / "fe" / "flow_metrics.json").write_text("{}")) and [
        "flow-eval", "--data", str(b / "root"), "--sequences", "00", "--out", str(w / "fe")], ["flow_metrics.json", "earlier result", "--overwrite"]),
    # reproduce
    ("plan with an unknown key", _plan("name: x\ndata: {test: ['01']}\nmethods: [{name: a, kind: mono}]\nseedz: [0]\n"), ["p.yaml", "seedz"]),
    ("plan whose test sequences train", _plan("name: x\ndata: {train: ['01'], test: ['01']}\nmethods: [{name: a, kind: mono}]\n"), ["p.yaml", "also train"]),
    ("plan with a YAML syntax error", _plan("name: x\nmethods: [{name: a, kind: mono}\n"), ["p.yaml", "line 3", "yaml syntax"]),
    ("reproduce --collect of a folder that is not there", lambda b, w: ["reproduce", "--plan", "configs/reproduce/demo.yaml", "--out", str(w / "none"),
                                                                          "--collect"], ["none", "no such folder", "without --collect"]),
    ("reproduce --collect of a folder where no run finished", lambda b, w: (w / "empty").mkdir() or [
        "reproduce", "--plan", "configs/reproduce/demo.yaml", "--out", str(w / "empty"), "--collect"], ["empty", "no run of plan demo", "without --collect"]),
    ("reproduce --data on a KITTI root without the plan's sequences", lambda b, w: (w / "kitti" / "sequences" / "05").mkdir(parents=True) or [
        "reproduce", "--plan", "configs/reproduce/demo.yaml", "--data", str(w / "kitti"), "--out", str(w / "out")], ["kitti", "00 01", "not a complete"]),
    ("reproduce --data whose sequence folder holds frames but no poses (a plan keeping every k-th frame)", lambda b, w: (
        (w / "h" / "sequences" / "00").mkdir(parents=True) or (w / "h" / "sequences" / "00" / "x.png").write_bytes(b"")) or [
        "reproduce", "--plan", "configs/reproduce/human.yaml", "--data", str(w / "h"), "--out", str(w / "out")], ["sequences", "00", "no poses"]),
    ("plan file missing", lambda b, w: ["reproduce", "--plan", str(w / "none.yaml")], ["none.yaml"]),
    # convert
    ("convert --out a file", lambda b, w: (w / "f").write_text("x") and ["convert", "--from", "folder", str(_rgb(b, w)), "--fps", "10", "--fov", "60",
                                                                           "--out", str(w / "f")], ["f", "is a file"]),
    ("convert a folder of mixed sizes", lambda b, w: (cv2.imwrite(str(_rgb(b, w) / "000009.png"), np.zeros((10, 10, 3), np.uint8)) and
                                                      ["convert", "--from", "folder", str(w / "imgs"), "--fps", "10", "--fov", "60", "--out", str(w / "k")]),
     ["000009.png", "share a size"]),
    ("convert --every 0", lambda b, w: ["convert", "--from", "folder", str(_rgb(b, w)), "--fps", "10", "--fov", "60", "--every", "0", "--out", str(w / "k")],
     ["--every"]),
    ("convert with an unknown format", lambda b, w: ["convert", "--from", "kitty", str(w), "--out", str(w / "k")], ["kitty", "tum"]),
    # compare
    ("compare a file that is not a result.zip", lambda b, w: (w / "r.zip").write_text("metrics") and ["compare", str(w / "r.zip")],
     ["r.zip", "not a readable clvo result.zip"]),
    ("compare a folder without a result.zip", lambda b, w: (w / "m").mkdir() or ["compare", str(w / "m")], ["result.zip", "no such result file"]),
]


@pytest.mark.parametrize("case,build,words", CASES, ids=[c[0] for c in CASES])
def test_bad_input(base, tmp_path, capsys, monkeypatch, case, build, words):
    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    w = tmp_path / "w"
    w.mkdir()
    argv = build(base, w)
    before = snapshot(w)
    capsys.readouterr()
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors: usage line and one error line
        rc = exc.code
    err = capsys.readouterr().err
    for p in w.rglob("*"):
        if p.is_dir():
            p.chmod(0o755)
    assert rc not in (0, None), f"{case}: exit {rc}"
    assert "Traceback" not in err
    errors = [ln for ln in err.splitlines() if "error" in ln]
    assert len(errors) == 1, err
    for word in words:
        assert word.lower() in errors[0].lower(), f"{case}: {word!r} not in {errors[0]!r}"
    assert snapshot(w) == before, f"{case}: the folder changed"


def test_the_corpus_covers_every_command(base, tmp_path, monkeypatch):
    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    named = {"metrics", "synth", "train", "eval", "infer", "baseline", "pretrain-flow", "flow-eval", "reproduce", "convert", "adapt", "compare"}
    covered = set()
    for i, (_, build, _) in enumerate(CASES):
        (tmp_path / str(i)).mkdir()
        covered.add(build(base, tmp_path / str(i))[0])
    assert named <= covered, named - covered
    assert len(CASES) >= 40


def test_a_read_only_output_folder(base, tmp_path, capsys, monkeypatch):
    """Writing where the user may not (simulated: this suite may run as root, which ignores modes)."""
    folder = _rgb(base, tmp_path)
    ro = tmp_path / "ro"
    ro.mkdir()
    real_mkdir = Path.mkdir

    def refuse(self, *a, **k):
        if str(self).startswith(str(ro)):
            raise PermissionError(13, "Permission denied", str(self))
        return real_mkdir(self, *a, **k)

    monkeypatch.setattr(Path, "mkdir", refuse)
    before = snapshot(tmp_path)
    assert main(["convert", "--from", "folder", str(folder), "--fps", "10", "--fov", "60", "--out", str(ro / "k"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and str(ro / "k") in err and "permission denied" in err.lower()
    assert snapshot(tmp_path) == before


def test_every_option_has_a_help_text_and_shows_its_default():
    import argparse

    from clvo.cli.main import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert len(sub.choices) == 13  # every command, compare included
    for name, parser in sub.choices.items():
        assert issubclass(parser.formatter_class, argparse.ArgumentDefaultsHelpFormatter), name
        for action in parser._actions:
            assert action.help, f"clvo {name} {action.option_strings or action.dest} has no help text"
        fmt = parser.formatter_class(name)
        for action in parser._actions:
            if not (no_default(action) or action.default == [] or action.required):
                assert "default" in fmt._get_help_string(action), f"clvo {name} {action.option_strings} hides its default {action.default!r}"
