"""``clvo reproduce`` end to end on a tiny plan (a learned row and a classical row, one seed, a
few steps): results.json against ``clvo metrics`` on the files it names, repeats that run nothing,
``--collect`` with a run deleted, the commands for a cluster, and the report's pieces."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from clvo.cli.main import main
from clvo.evaluation.result import Result
from clvo.experiments.plan import CHECKPOINT_KINDS, load_plan, slug
from clvo.experiments.report import plateau_rows, reading, table_i
from clvo.experiments.results import _stats, validation_curve

from .helpers import tiny_budget

pytestmark = pytest.mark.xdist_group("reproduce")  # one worker builds the module's fixture, not both

ROOT = Path(__file__).resolve().parents[1]

PLAN = """
name: tiny
data:
  root: {root}
  train: ["00", "01"]
  val: ["02"]
  test: ["03", "04"]
  synth: {{preset: demo, seed: 5, stereo: false, frames: 150, size: 64x192, sequences: ["00", "01", "02", "03", "04"]}}
seeds: [0]
{budget}methods:
  - {{name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml, curve: GA-CL}}
  - {{name: VISO2-M-like, kind: mono, group: classical}}
  - {{name: ORB-SLAM3 (mono), kind: orbslam3, group: classical}}
  - {{name: "alpha=0", config: configs/deepvo_demo.yaml, overrides: ["curriculum.alphas=[0.0]"], group: alpha-sweep}}
  - {{name: "alpha=1", config: configs/deepvo_demo.yaml, overrides: ["curriculum.alphas=[1.0]"], group: alpha-sweep}}
compare: [DeepVO (GA-CL), VISO2-M-like]
choices:
  - {{what: the mono row's parallax, chosen: "0.4", among: ["0.2"], data: {root}, sequences: ["03"], methods: [VISO2-M-like]}}
  - {{what: the learning rate, chosen: "1e-4", data: {root}, sequences: ["02"]}}
"""


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    d = tmp_path_factory.mktemp("reproduce")
    plan = d / "tiny.yaml"
    plan.write_text(PLAN.format(root=d / "data", budget=tiny_budget(d / "cache")))
    out = d / "out"
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--no-progress"]) == 0
    return plan, out, json.loads((out / "results.json").read_text())


def test_the_tested_checkpoint_is_recorded(reproduced):
    """done.json, results.json and the report say which weights each learned run was tested with:
    best.ckpt's epoch, the curriculum stage that epoch trained, and the validation value."""
    import torch

    _, folder, results = reproduced
    run = folder / "runs" / slug("DeepVO (GA-CL)") / "seed0"
    ck = torch.load(run / "checkpoints" / "best.ckpt", map_location="cpu", weights_only=False)
    last = ck["clvo"]["curriculum"]["history"][-1]
    tested = json.loads((run / "done.json").read_text())["tested"]
    assert (tested["epoch"], tested["global_step"], tested["stage"], tested["val_loss"]) == (ck["epoch"] + 1, ck["global_step"], last["stage"],
                                                                                            pytest.approx(last["val_loss"]))
    assert tested["alpha"] == (1.0, 0.5, 0.1)[last["stage"]]  # GA-CL's stages
    assert "optimizer_states" not in ck and tested["monitor"] == ck["clvo"]["monitor"]["name"] and tested["monitor_value"] is not None
    assert results["methods"]["DeepVO (GA-CL)"]["seeds"]["0"]["tested"] == tested
    assert results["methods"]["VISO2-M-like"]["seeds"]["0"]["tested"] is None
    report = (folder / "report.md").read_text()
    assert f"DeepVO (GA-CL): seed 0: best.ckpt of epoch {tested['epoch']} (stage {tested['stage'] + 1}, alpha {tested['alpha']:g}" in report


def test_every_number_equals_clvo_metrics_on_the_file_it_names(reproduced, tmp_path):
    """results.json names each file relative to itself; clvo metrics on those files gives the numbers."""
    _, folder, results = reproduced
    checked = 0
    for name in ("DeepVO (GA-CL)", "VISO2-M-like"):
        for k, seed in results["methods"][name]["seeds"].items():
            saved = Result.load(folder / "runs" / slug(name) / f"seed{k}" / "result.zip")  # for clvo compare
            assert saved.label == f"{name} seed{k}"
            for seq, s in seed["sequences"].items():
                assert saved.metrics["sequences"][seq]["t_err_pct"] == s["t_err_pct"]
                out = tmp_path / f"{slug(name)}_{seq}"
                assert not Path(s["ground_truth"]).is_absolute() and not Path(s["trajectory"]).is_absolute()
                assert main(["metrics", "--gt", str(folder / s["ground_truth"]), "--est", str(folder / s["trajectory"]), "--out", str(out),
                             "--no-plots"]) == 0
                ref = json.loads((out / "metrics.json").read_text())["sequences"][seq]
                assert s["t_err_pct"] is not None and s["t_err_pct"] == ref["t_err_pct"]
                assert s["r_err_deg_per_100m"] == ref["r_err_deg_per_100m"]
                checked += 1
            assert seed["avg"]["t_err_pct"] == pytest.approx(np.mean([s["t_err_pct"] for s in seed["sequences"].values()]), rel=1e-12)
    assert checked == 4
    m = results["methods"]["DeepVO (GA-CL)"]
    assert m["mean"]["avg"]["t_err_pct"] == m["seeds"]["0"]["avg"]["t_err_pct"] and m["std"]["avg"]["t_err_pct"] is None
    assert results["methods"]["ORB-SLAM3 (mono)"]["not_run"] or results["methods"]["ORB-SLAM3 (mono)"]["seeds"]
    assert results["commit"] and results["versions"]["torch"].startswith("2.")


def test_a_run_made_under_another_budget_is_refused_not_reused(reproduced, capsys):
    """Repeating the plan with another --budget must not report the old runs as the new budget's:
    it names each run and what changed, and touches nothing; --collect still reports them, warned."""
    plan, out, _ = reproduced
    copy = out.parent / "other_budget"
    shutil.copytree(out, copy)
    run = copy / "runs" / "deepvo_ga-cl" / "seed0"
    stamp = (run / "done.json").stat().st_mtime_ns
    capsys.readouterr()
    assert main(["reproduce", "--plan", str(plan), "--out", str(copy), "--budget", "2", "--no-progress"]) == 2
    said = capsys.readouterr().err
    assert f"{run}: curriculum.max_epochs 1 -> 2" in said and "3 run(s)" in said
    assert (run / "done.json").stat().st_mtime_ns == stamp and "running" not in said
    assert main(["reproduce", "--plan", str(plan), "--out", str(copy), "--budget", "1", "--no-progress"]) == 0
    assert "other settings" not in capsys.readouterr().out
    assert main(["reproduce", "--plan", str(plan), "--out", str(copy), "--budget", "2", "--collect"]) == 0
    assert "warning" in capsys.readouterr().out


def test_a_repeat_runs_nothing_and_collect_marks_a_deleted_run(reproduced, capsys):
    plan, out, _ = reproduced
    run = out / "runs" / "deepvo_ga-cl" / "seed0"
    stamps = {p: p.stat().st_mtime_ns for p in [run / "done.json", run / "checkpoints" / "last.ckpt", run / "test" / "03.txt"]}
    capsys.readouterr()
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--no-progress"]) == 0
    said = capsys.readouterr().out
    assert said.count("finished already") == 4 and "done in" not in said
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    copy = out.parent / "copy"
    shutil.copytree(out, copy)
    shutil.rmtree(copy / "runs" / "viso2-m-like")
    assert main(["reproduce", "--plan", str(plan), "--out", str(copy), "--collect"]) == 0
    res = json.loads((copy / "results.json").read_text())
    assert res["methods"]["VISO2-M-like"]["missing"] == [0] and not res["methods"]["VISO2-M-like"]["seeds"]
    assert res["methods"]["DeepVO (GA-CL)"]["seeds"]
    assert "missing seeds 0" in (copy / "report.md").read_text()
    assert not (copy / "runs" / "viso2-m-like").exists()  # --collect ran nothing


def test_an_interrupted_run_resumes(reproduced, capsys):
    plan, out, _ = reproduced
    run = out / "runs" / "deepvo_ga-cl" / "seed0"
    before = (run / "test" / "03.txt").read_text()
    (run / "done.json").unlink()
    (run / "trained.json").unlink()
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--no-progress", "--only", "deepvo_ga-cl/seed0"]) == 0
    assert "done in" in capsys.readouterr().out
    assert (run / "done.json").is_file() and (run / "test" / "03.txt").read_text() == before
    assert len(validation_curve(run)) == 3  # Lightning's CSV logger deletes the log it resumes; the earlier one is kept


def test_a_run_held_by_another_process_is_refused(reproduced, capsys):
    from clvo.experiments.execute import run_lock
    from clvo.experiments.plan import load_plan
    from clvo.experiments.runs import plan_runs

    plan, out, _ = reproduced
    run = next(r for r in plan_runs(load_plan(plan), out) if r.key == "viso2-m-like/seed0")
    (run.dir / "done.json").rename(run.dir / "done.json.kept")
    try:
        with run_lock(run):  # as another process running it would hold it
            capsys.readouterr()
            assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--only", "viso2-m-like/seed0"]) == 2
            assert "another process" in capsys.readouterr().err
            assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--no-progress"]) == 0
            said = capsys.readouterr().out
            assert "VISO2-M-like seed 0: left alone" in said and not (run.dir / "done.json").exists()
    finally:
        (run.dir / "done.json.kept").rename(run.dir / "done.json")
        assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--collect"]) == 0


def test_print_commands_gives_one_self_contained_line_per_run(reproduced, capsys):
    plan, out, _ = reproduced
    capsys.readouterr()
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--seeds", "2", "--print-commands"]) == 0
    printed = capsys.readouterr()
    lines = printed.out.splitlines()  # every line a run: what GNU parallel or a job array takes as it is
    assert "--prepare" in printed.err.splitlines()[0] and "--collect" in printed.err.splitlines()[-1]
    assert len(lines) == 8  # two seeds of each learned row, one run per deterministic baseline
    assert {x.split("--only ")[1] for x in lines} == {"deepvo_ga-cl/seed0", "deepvo_ga-cl/seed1", "viso2-m-like/seed0", "orb-slam3_mono/seed0",
                                                      "alpha_0/seed0", "alpha_0/seed1", "alpha_1/seed0", "alpha_1/seed1"}
    for x in lines:
        assert f"--plan {plan}" in x and f"--out {out}" in x and "--data " in x and "--seeds 2" in x


def test_report_holds_table_figures_and_header(reproduced):
    _, out, _ = reproduced
    md, page = (out / "report.md").read_text(), (out / "report.html").read_text()
    for text in ("## Table I", "DeepVO (GA-CL) t_err (%)", "| 03 |", "| avg |", "not run", "commit ", "command: clvo reproduce", "## What this shows"):
        assert text in md
    for fig in ("fig5_trajectories.png", "fig6_errors.png", "fig9_ablation.png", "fig2_alpha.png"):
        assert (out / "figures" / fig).read_bytes()[:4] == b"\x89PNG"
        assert f"figures/{fig}" in md
    assert page.count("data:image/png;base64,") == 4 and "<table>" in page
    assert "alpha=0 t_err" not in md  # the sweep is Fig. 2's, not a row of Table I


def test_a_choice_made_on_the_test_data_is_said_in_the_report(reproduced):
    """The plan's first choice was made on its test sequence 03, the second on validation sequence
    02: results.json records which touched the test data, and the report names that one instead of
    calling the test data untouched."""
    _, out, results = reproduced
    assert [(c["what"], c["on_test"]) for c in results["choices"]] == [("the mono row's parallax", True), ("the learning rate", False)]
    md = (out / "report.md").read_text()
    assert "this choice was made with the test data in view" in md and "on which no setting was chosen" not in md
    assert "the mono row's parallax: 0.4, on " in md and "(sequence 03), for VISO2-M-like" in md
    assert "## Choices made on results" in md and "the learning rate: 1e-4; chosen on " in md


@pytest.mark.parametrize("val, share, said", [([], 0.1, "validation the last 10% of each training sequence, test"),
                                              (["02"], 0.0, "validation 02, test"),
                                              (["02"], 0.1, "validation 02 + the last 10% of each training sequence, test")])
def test_header_names_the_validation_data(tmp_path, val, share, said):
    from clvo.experiments.build import header

    plan = tmp_path / "tiny.yaml"
    plan.write_text(PLAN.format(root=tmp_path / "data", budget=tiny_budget(tmp_path / "cache")))
    results = {"data": {"real": False, "root": "r", "train": ["00"], "val": val, "val_from_train": share, "test": ["03"]},
               "methods": {}, "commit": "c", "versions": {}}
    assert said in header(load_plan(plan), results, [], "clvo reproduce", 1.0, 0.0)[0]


def test_alpha_sweep_rows_train_one_stage_at_their_alpha(reproduced):
    from clvo.experiments.build import sweep_points
    from clvo.experiments.plan import load_plan

    plan_file, out, results = reproduced
    for name, alpha in (("alpha_0", 0.0), ("alpha_1", 1.0)):
        curve = validation_curve(out / "runs" / name / "seed0")
        assert [r["stage"] for r in curve] == [0] and curve[0]["alpha"] == alpha
    points = sweep_points(load_plan(plan_file), out, results)
    assert sorted(p[0] for p in points) == [0.0, 1.0]
    assert all(p[1] == results["methods"][n]["mean"]["avg"]["t_err_pct"] for p, n in zip(sorted(points), ["alpha=0", "alpha=1"]))
    assert all(p[3] == results["methods"][n]["std"]["avg"]["t_err_pct"] for p, n in zip(sorted(points), ["alpha=0", "alpha=1"]))


def test_validation_curve_follows_the_curriculum(reproduced):
    _, out, _ = reproduced
    curve = validation_curve(out / "runs" / "deepvo_ga-cl" / "seed0")
    assert [r["stage"] for r in curve] == [0, 1, 2]  # one epoch per stage
    assert [r["alpha"] for r in curve] == [1.0, 0.5, pytest.approx(0.1)]
    assert all(r["t_err_pct"] > 0 for r in curve)


def test_results_keep_each_learned_runs_validation_curve(reproduced):
    """results.json holds the curve Fig. 9 draws (from the run's CSV logs), so a reader can check
    where a row stopped falling without the run folders; rows that do not learn keep none."""
    _, out, results = reproduced
    for name, entry in results["methods"].items():
        for seed, res in entry["seeds"].items():
            if entry["kind"] == "learned":
                assert res["validation"] == validation_curve(out / "runs" / slug(name) / f"seed{seed}")
            else:
                assert "validation" not in res


def test_plateau_rows_compare_the_best_so_far_twenty_epochs_apart():
    falling = [{"epoch": e, "t_err_pct": 10.0 - 0.1 * e} for e in range(30)]  # best 9.1 at epoch 9, 20 before the last (29), 7.1 there
    flat = [{"epoch": e, "t_err_pct": 5.0 if e != 3 else 4.0} for e in range(25)]  # best 4.0 from epoch 3 on
    short = [{"epoch": e, "t_err_pct": 1.0} for e in range(20)]  # 20 epochs: no window to compare
    loss_only = [{"epoch": e, "t_err_pct": None, "loss": 1.0} for e in range(40)]
    results = {"methods": {"A": {"seeds": {"0": {"validation": falling}, "1": {"validation": flat}}},
                           "B": {"seeds": {"0": {"validation": short}, "1": {"validation": loss_only}}}, "C": {"seeds": {"0": {}}}}}
    assert plateau_rows(results) == [["A", "30, 25", "9.10 -> 7.10, 4.00 -> 4.00", "22, 0"]]


def test_mean_and_spread_are_over_seeds():
    mean, sd = _stats([10.0, 12.0, 17.0])
    assert mean == pytest.approx(13.0) and sd == pytest.approx(np.sqrt(((3**2) + 1 + 4**2) / 2))
    assert _stats([5.0]) == (5.0, None) and _stats([None]) == (None, None)
    seq = {"t_err_pct": 13.0, "r_err_deg_per_m": 0.02, "r_err_deg_per_100m": 2.0}
    sd_ = {"t_err_pct": 3.6, "r_err_deg_per_m": 0.001, "r_err_deg_per_100m": 0.1}
    entry = {"not_run": None, "seeds": {"0": {}, "1": {}}, "mean": {"sequences": {"06": seq}, "avg": seq}, "std": {"sequences": {"06": sd_}, "avg": sd_}}
    results = {"data": {"test": ["06"], "real": False}, "methods": {"A": entry, "B": {**entry, "not_run": "no peer"}}}
    head, rows = table_i(results, ["A", "B"], False)
    assert head[:3] == ["seq", "A t_err (%)", "A r_err (deg/m)"]
    assert rows[0][:3] == ["06", "13.00 ± 3.60", "0.0200 ± 0.0010"] and rows[0][3] == "not run"
    head, _ = table_i(results, ["A"], True)
    assert "paper CL-VO t_err (%)" in head


def test_reading_says_when_seeds_cannot_separate_two_methods():
    def entry(t, sd):
        v = {"t_err_pct": t, "r_err_deg_per_m": 0.02, "r_err_deg_per_100m": 2.0}
        return {"seeds": {"0": {}, "1": {}}, "mean": {"avg": v}, "std": {"avg": {**v, "t_err_pct": sd}}}

    close = {"data": {"real": False}, "methods": {"A": entry(10.0, 2.0), "B": entry(11.0, 2.0)}}
    apart = {"data": {"real": False}, "methods": {"A": entry(5.0, 0.5), "B": entry(11.0, 0.5)}}
    assert "cannot tell the two apart" in reading(close, ["A", "B"], "")
    text = reading(apart, ["A", "B"], "")
    assert "55 % lower" in text and "larger than the seed-to-seed variation" in text


@pytest.mark.parametrize("edit, message", [
    (lambda p: p.replace('test: ["03", "04"]', 'test: ["02", "03"]'), "also train or validate"),
    (lambda p: p.replace("kind: mono", "kind: viso3"), "kind must be one of"),
    (lambda p: p.replace("seeds: [0]", "seeds: [0]\nsedes: [1]"), "sedes"),
    (lambda p: p.replace("compare: [DeepVO (GA-CL), VISO2-M-like]", "compare: [DeepVO]"), "compare must name two"),
    (lambda p: p.replace('sequences: ["03"], methods', 'sequences: ["03"], on_test: false, methods'), "on_test is false, but"),
    (lambda p: p.replace("methods: [VISO2-M-like]}", "methods: [VISO2-M]}"), r"methods \['VISO2-M'\] are not rows"),
    (lambda p: p.replace("what: the learning rate, ", ""), "what, chosen and data are needed"),
])
def test_bad_plans_are_refused_naming_the_file(tmp_path, edit, message):
    plan = tmp_path / "bad.yaml"
    plan.write_text(edit(PLAN.format(root=tmp_path, budget=tiny_budget(tmp_path))))
    with pytest.raises(ValueError, match=message) as exc:
        load_plan(plan)
    assert str(plan) in str(exc.value)


def test_the_shipped_plans_load():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    for f in sorted((root / "configs" / "reproduce").glob("*.yaml")):
        plan = load_plan(f)
        assert plan.methods and plan.data.test
        for m in plan.methods:
            assert m.kind != "learned" or (root / m.config).is_file(), f"{f}: {m.config}"
            assert m.kind not in CHECKPOINT_KINDS or (root / m.checkpoint).is_file(), f"{f}: {m.checkpoint}"


def test_mean_motion_row_moves_every_frame_by_the_training_frames_mean_step(tmp_path):
    """Training streets at 1 m and 3 m a frame (9 steps each, straight ahead): every test frame
    moves 2 m forward; validation tails (val_from_train) are left out of the mean."""
    from clvo.experiments.execute import execute
    from clvo.experiments.plan import Method, Plan, PlanData
    from clvo.experiments.runs import Run
    from clvo.io import read_kitti_poses, write_kitti_poses

    root = tmp_path / "root"

    def street(name, n, step):
        poses = np.tile(np.eye(4), (n, 1, 1))
        poses[:, 2, 3] = step * np.arange(n)
        write_kitti_poses(root / "poses" / f"{name}.txt", poses)
        (root / "sequences" / name / "image_2").mkdir(parents=True)
        for k in range(n):
            (root / "sequences" / name / "image_2" / f"{k:06d}.png").write_bytes(b"")

    street("00", 10, 1.0)
    street("01", 10, 3.0)
    street("02", 6, 0.5)
    plan = Plan(name="t", data=PlanData(root=str(root), train=["00", "01"], test=["02"]), seeds=[0], methods=[Method("mean motion", "mean-motion")])
    run = Run(plan.methods[0], 0, tmp_path / "run")
    assert execute(plan, tmp_path / "plan.yaml", run, str(root)) == "done"
    est = read_kitti_poses(run.dir / "test" / "02.txt").poses
    assert np.allclose(est[:, 2, 3], 2.0 * np.arange(6), atol=1e-9) and np.allclose(est[:, :2, 3], 0, atol=1e-9)
    plan.data.val_from_train = 0.3  # the last 3 frames of each street validate: 6 steps each remain, still 1 and 3 m
    street("03", 10, 1.0)
    plan.data.train = ["00", "03", "01"]  # now 12 steps of 1 m and 6 of 3 m: 1.667 m a frame
    run = Run(plan.methods[0], 1, tmp_path / "run1")
    execute(plan, tmp_path / "plan.yaml", run, str(root))
    est = read_kitti_poses(run.dir / "test" / "02.txt").poses
    assert np.allclose(np.diff(est[:, 2, 3]), (12 * 1.0 + 6 * 3.0) / 18, atol=1e-9)


def test_reading_compares_learned_rows_with_the_mean_motion_row():
    def entry(t, kind, group):
        v = {"t_err_pct": t, "r_err_deg_per_m": 0.02, "r_err_deg_per_100m": 2.0}
        return {"kind": kind, "group": group, "seeds": {"0": {}}, "mean": {"avg": v}, "std": {"avg": {**v, "t_err_pct": None}}}

    res = {"data": {"real": True}, "methods": {"A": entry(12.0, "learned", "main"), "B": entry(30.0, "learned", "main"),
                                               "mean motion": entry(22.4, "mean-motion", "reference")}}
    assert "of the learned rows, A is below it" in reading(res, [], "")
    res["methods"]["A"] = entry(25.0, "learned", "main")
    assert "no learned row is below it" in reading(res, [], "")


HUMAN_PLAN = """
name: tiny-human
data:
  root: {root}
  train: ["00", "01"]
  val: ["02"]
  test: ["03"]
  synth: {{preset: walk, seed: 3, stereo: false, frames: 90, size: 64x128, every: 3, sequences: ["00", "01", "02", "03"]}}
table: path
seeds: [0]
{budget}methods:
  - {{name: DeepVO, config: configs/deepvo_human_tiny.yaml, overrides: [curriculum=relative]}}
  - {{name: mean motion, kind: mean-motion, group: reference}}
compare: [DeepVO, mean motion]
"""


def test_human_motion_plan_subsamples_and_reports_path_errors(tmp_path):
    """Every 3rd of 90 rendered frames is kept (as the paper keeps every 6th); the table gives ATE and
    RPE, which equal clvo metrics on the trajectory files, and Fig. 8 is drawn."""
    plan = tmp_path / "human.yaml"
    plan.write_text(HUMAN_PLAN.format(root=tmp_path / "data", budget=tiny_budget(tmp_path / "cache", f"data.root={tmp_path / 'data'}")))
    out = tmp_path / "out"
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--no-progress"]) == 0
    rendered = np.loadtxt(tmp_path / "data" / "rendered" / "poses" / "03.txt")
    kept = np.loadtxt(tmp_path / "data" / "poses" / "03.txt")
    assert len(rendered) == 90 and len(kept) == 30
    T = np.tile(np.eye(4), (90, 1, 1))
    T[:, :3, :] = rendered.reshape(-1, 3, 4)
    np.testing.assert_allclose(kept.reshape(-1, 3, 4), (np.linalg.inv(T[0]) @ T[::3])[:, :3, :], atol=1e-12)
    results = json.loads((out / "results.json").read_text())
    s = results["methods"]["DeepVO"]["seeds"]["0"]["sequences"]["03"]
    assert s["t_err_pct"] is None  # a few metres of walking: no 100 m segment
    assert main(["metrics", "--gt", str(out / s["ground_truth"]), "--est", str(out / s["trajectory"]), "--out", str(tmp_path / "m"), "--no-plots"]) == 0
    ref = json.loads((tmp_path / "m" / "metrics.json").read_text())["sequences"]["03"]
    assert s["ate_rmse_m"] == ref["ate_rmse_m"] and s["rpe_rot_rmse_deg"] == ref["rpe_rot_rmse_deg"]
    report = (out / "report.md").read_text()
    assert "ATE (m)" in report and "average ATE" in report and "t_err (%)" not in report
    assert (out / "figures" / "fig8_human.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "figures" / "fig9_validation.png").read_bytes()[:4] == b"\x89PNG"  # no ablation: the learned row's curve
    assert "figures/fig9_validation.png" in report and "every learned row" in report and "where each row stood" in report


def test_a_method_can_run_fewer_seeds_than_the_plan(tmp_path):
    """``seeds: 1`` on the alpha-sweep rows: one run each, while the other learned row keeps the
    plan's three seeds and a seed count below zero is refused."""
    from clvo.experiments.runs import plan_runs

    text = PLAN.format(root=tmp_path, budget=tiny_budget(tmp_path)).replace("seeds: [0]", "seeds: [0, 1, 2]")
    text = text.replace("group: alpha-sweep}", "group: alpha-sweep, seeds: 1}")
    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(text)
    runs = {(slug(r.method.name), r.seed) for r in plan_runs(load_plan(plan_file), tmp_path / "out")}
    assert runs == {("deepvo_ga-cl", 0), ("deepvo_ga-cl", 1), ("deepvo_ga-cl", 2), ("viso2-m-like", 0), ("orb-slam3_mono", 0),
                    ("alpha_0", 0), ("alpha_1", 0)}
    plan_file.write_text(text.replace("seeds: 1}", "seeds: -1}"))
    with pytest.raises(ValueError, match="seeds must be 0"):
        load_plan(plan_file)


@pytest.mark.parametrize("name", ["synthetic", "kitti", "demo", "human", "real"])
def test_no_two_rows_of_a_plans_figures_share_a_colour(name):
    """The synthetic plan has 15 rows; with one ten-colour cycle over all of them, Fig. 5 drew
    VISO2-M-like in CL-VO (relative only)'s blue and mean motion in the anti-curriculum's purple."""
    from pathlib import Path

    from clvo.experiments.build import figure_colours

    plan = load_plan(Path(__file__).resolve().parents[1] / "configs" / "reproduce" / f"{name}.yaml")
    col = figure_colours(plan)
    drawn = [m.name for m in plan.methods if m.group != "alpha-sweep"]
    assert sorted(col) == sorted(drawn) and len(set(col.values())) == len(drawn)


@pytest.mark.parametrize("plan_file", sorted((ROOT / "configs" / "reproduce").glob("*.yaml")), ids=lambda p: p.stem)
def test_every_learned_run_of_every_shipped_plan_builds_its_training_config(plan_file):
    """The training config of each learned run is what ``clvo reproduce`` would start (the Malaga
    plan's could not: its Malaga test names 03 04 09 were checked against KITTI's training names)."""
    from clvo.experiments.runs import plan_runs, run_config

    plan = load_plan(plan_file)
    learned = [r for r in plan_runs(plan, "runs/x") if r.method.config]
    assert learned
    for r in learned:
        cfg = run_config(plan, plan_file, r, plan.data.root)
        assert cfg.data.train == plan.data.train and cfg.seed == r.seed
        assert cfg.data.test == ([] if plan.data.test_root else plan.data.test)


@pytest.mark.parametrize("results_file", sorted((ROOT / "docs" / "results").glob("*/results.json")), ids=lambda p: p.parent.name)
def test_committed_reports_say_which_choices_touched_their_test_data(results_file):
    """Every committed results.json records the choices behind its rows, and its report's sentence on
    the test data is the one those choices give: no report calls its test data untouched where a
    recorded choice was made on it. The real plan's results were made with the plan as it then was:
    each choice they record is in today's plan unchanged (the plan has one made since, VISO2-M-like's
    road ahead of 2026-12-21, which the committed VISO2-M-like row predates, as README says)."""
    from clvo.experiments.plan import choice_records
    from clvo.experiments.report import held_out_sentence

    results = json.loads(results_file.read_text())
    md = (results_file.parent / "report.md").read_text()
    assert "choices" in results
    assert held_out_sentence(results) in md
    for c in results["choices"]:
        assert c["what"] in md and (not c["on_test"] or "made with the test data in view" in md)
    if results["choices"] and any(c["on_test"] for c in results["choices"]):
        assert "on which no setting was chosen" not in md
    if results["plan"] == "real":
        today = choice_records(load_plan(ROOT / "configs" / "reproduce" / "real.yaml"))
        assert results["choices"] and all(c in today for c in results["choices"])


@pytest.mark.parametrize("results_file", sorted((ROOT / "docs" / "results").glob("*/results.json")), ids=lambda p: p.parent.name)
def test_committed_results_name_their_files_relative_to_themselves(results_file):
    from clvo.experiments.build import FILE_KEYS

    results = json.loads(results_file.read_text())
    named = [s[k] for e in results["methods"].values() for seed in e["seeds"].values() for s in seed["sequences"].values()
             for k in FILE_KEYS if s.get(k)]
    assert named and not [p for p in named if Path(p).is_absolute()]


REAL_PLAN = """
name: real-tiny
data:
  root: {root}
  train: ["00", "01"]
  val: ["02"]
  test: ["06"]
  test_root: {test_root}
  synth: {{preset: randomized, seed: 5, stereo: false, frames: 20, size: 64x192, sequences: ["00", "01", "02"]}}
table: real
seeds: [0, 1]
methods:
  - {{name: shipped, kind: checkpoint, checkpoint: {checkpoint}}}
  - {{name: shipped + adapt, kind: adapted, checkpoint: {checkpoint}, overrides: [steps=3]}}
  - {{name: shipped + road scale, kind: road-scaled, checkpoint: {checkpoint}, overrides: [camera_height=1.65]}}
  - {{name: mean motion, kind: mean-motion, group: reference}}
"""


def test_real_plan_runs_a_checkpoint_as_it_is_and_after_adaptation(tmp_path):
    """Trained on renders, tested on real frames of another root: the checkpoint row runs once, the
    adapted row once per seed (adapting on the test frames, never their poses), the road-scaled row
    once with the checkpoint's rotations and directions; results.json's ATE after Sim(3) and path
    ratio equal clvo metrics on the files it names."""
    from .conftest import shared
    from .helpers import tiny_checkpoint

    test_root = shared("kitti_mini")
    ck = tiny_checkpoint(tmp_path / "tiny.ckpt", cache_dir=tmp_path / "cache")
    plan = tmp_path / "real.yaml"
    plan.write_text(REAL_PLAN.format(root=tmp_path / "data", test_root=test_root, checkpoint=ck))
    out = tmp_path / "out"
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--no-progress"]) == 0
    results = json.loads((out / "results.json").read_text())
    m = results["methods"]
    assert list(m["shipped"]["seeds"]) == ["0"] and list(m["shipped + adapt"]["seeds"]) == ["0", "1"]
    s = m["shipped + adapt"]["seeds"]["1"]["sequences"]["06"]
    assert main(["metrics", "--gt", str(out / s["ground_truth"]), "--est", str(out / s["trajectory"]), "--out", str(tmp_path / "m"), "--no-plots"]) == 0
    ref = json.loads((tmp_path / "m" / "metrics.json").read_text())["sequences"]["06"]
    assert s["ate_rmse_sim3_m"] == ref["ate_rmse_sim3_m"] and s["path_length_ratio"] == ref["path_length_ratio"]
    log = json.loads((out / "runs" / "shipped_adapt" / "seed1" / "test" / "06_adapt.json").read_text())
    assert log["config"]["seed"] == 1 and log["config"]["steps"] == 3 and log["pairs"] == 50
    shipped = np.loadtxt(out / m["shipped"]["seeds"]["0"]["sequences"]["06"]["trajectory"])
    assert not np.allclose(shipped, np.loadtxt(out / s["trajectory"]), atol=1e-6)
    report = (out / "report.md").read_text()
    assert "ATE Sim(3) (m)" in report and "path ratio" in report and "trained on rendered frames only" in report
    assert list(m["shipped + road scale"]["seeds"]) == ["0"]
    road = np.loadtxt(out / m["shipped + road scale"]["seeds"]["0"]["sequences"]["06"]["trajectory"]).reshape(-1, 3, 4)
    own = shipped.reshape(-1, 3, 4)
    def step(P):  # each frame's relative rotation and translation in the frame before
        return np.einsum("nji,njk->nik", P[:-1, :, :3], P[1:, :, :3]), np.einsum("nji,nj->ni", P[:-1, :, :3], P[1:, :, 3] - P[:-1, :, 3])

    (r_road, t_road), (r_own, t_own) = step(road), step(own)
    np.testing.assert_allclose(r_road, r_own, atol=1e-5)  # the rotation is the model's
    unit = lambda t: t / np.linalg.norm(t, axis=1, keepdims=True)  # noqa: E731
    np.testing.assert_allclose(unit(t_road), unit(t_own), atol=1e-4)  # and so is the direction; only the lengths change
    assert not np.allclose(np.linalg.norm(t_road, axis=1), np.linalg.norm(t_own, axis=1), rtol=0.01)
    log = json.loads((out / "runs" / "shipped_road_scale" / "seed0" / "test" / "06_road_scale.json").read_text())
    assert log["pairs"] == 50 and log["camera_height_m"] == 1.65 and log["scale_window"] == 5


@pytest.mark.parametrize("edit, message", [
    (lambda p: p.replace("kind: checkpoint, checkpoint: X", "kind: checkpoint"), "needs a checkpoint"),
    (lambda p: p.replace("overrides: [steps=3]", "overrides: [stepz=3]"), "stepz=3"),
    (lambda p: p.replace("overrides: [camera_height=1.65]", "overrides: [camera_heigth=1.65]"), "camera_heigth"),
    (lambda p: p.replace("table: real", "table: reel"), "table must be one of"),
])
def test_bad_real_plans_are_refused(tmp_path, edit, message):
    plan = tmp_path / "bad.yaml"
    plan.write_text(edit(REAL_PLAN.format(root=tmp_path, test_root=tmp_path, checkpoint="X")))
    with pytest.raises(ValueError, match=message):
        load_plan(plan)


def test_committed_real_results_recompute_from_their_committed_trajectories():
    """docs/results/real commits its trajectories: every ATE after Sim(3) and path ratio in its
    results.json equals clvo's evaluation of the files it names (ground truth from ../shared)."""
    from clvo.evaluation.absolute import ate, path_length_ratio
    from clvo.io import read_kitti_poses

    folder = ROOT / "docs" / "results" / "real"
    results = json.loads((folder / "results.json").read_text())
    checked = 0
    for entry in results["methods"].values():
        for seed in entry["seeds"].values():
            for s in seed["sequences"].values():
                gt_file = folder / s["ground_truth"]
                if not gt_file.is_file():
                    pytest.skip(f"{gt_file} is absent: the ground truth lives in ../shared/data beside the clone")
                gt, est = read_kitti_poses(gt_file).poses, read_kitti_poses(folder / s["trajectory"]).poses
                assert ate(gt, est, "sim3")[0] == pytest.approx(s["ate_rmse_sim3_m"], rel=1e-9)
                assert path_length_ratio(gt, est) == pytest.approx(s["path_length_ratio"], rel=1e-9)
                checked += 1
    assert checked == 18  # 9 runs x 2 clips


def test_fig9_draws_only_runs_that_logged_epochs(tmp_path):
    """A learned run whose CSV logs are gone (a report rebuilt from its committed trajectories) has no
    validation curve: Fig. 9 leaves it out, and with no curve at all there is no Fig. 9, where the
    report used to stop with "max() arg is an empty sequence". Runs that logged only the validation
    loss (paths shorter than the devkit's segments) get one panel, the loss."""
    from clvo.experiments.figures import validation_curves

    curve = [{"epoch": e, "t_err_pct": 10.0 - e, "r_err_deg_per_100m": 3.0, "stage": e // 2} for e in range(4)]
    col = {"logged": "tab:red", "gone": "tab:blue"}
    assert validation_curves({"gone": {"curves": {0: []}}}, {"gone": "gone"}, tmp_path / "none.png", col, "t") is None
    assert not (tmp_path / "none.png").exists()
    out = validation_curves({"gone": {"curves": {0: []}}, "logged": {"curves": {0: curve}}}, {"gone": "gone", "logged": "logged"},
                            tmp_path / "fig9.png", col, "t")
    assert out is not None and out.stat().st_size > 1000
    width = lambda p: int.from_bytes(p.read_bytes()[16:20], "big")  # the PNG header's IHDR width
    losses = [{"epoch": e, "t_err_pct": None, "r_err_deg_per_100m": None, "loss": 1.0 / (e + 1), "stage": 0} for e in range(4)]
    one = validation_curves({"walk": {"curves": {0: losses}}}, {"walk": "walk"}, tmp_path / "loss.png", {"walk": "tab:red"}, "t")
    assert width(one) < 0.6 * width(out)  # no devkit segment in validation: one panel, the loss


@pytest.mark.parametrize("results_file", sorted((ROOT / "docs" / "results").glob("*/results.json")), ids=lambda p: p.parent.name)
def test_committed_errors_recompute_from_their_committed_files(results_file, tmp_path):
    """Where a committed report keeps its trajectories and ground truth beside it, every t_err, r_err,
    ATE and RPE in its results.json is the devkit's on those files, as clvo metrics computes them
    (the human plan's walks are shorter than the devkit's segments: ATE and RPE only); a sequence
    without ground truth (the Malaga plans) has its distances to GPS from ``clvo metrics --gps``."""
    from clvo.evaluation.report import evaluate_sequences
    from clvo.evaluation.sequences import load_pair

    folder, results = results_file.parent, json.loads(results_file.read_text())
    runs = [(m, k, seed) for m, e in results["methods"].items() for k, seed in e["seeds"].items()
            if seed.get("protocol", "devkit") == "devkit" and seed.get("alignment", "none") == "none"]
    files = [folder / s[k] for _, _, seed in runs for s in seed["sequences"].values()
             for k in (("trajectory", "ground_truth") if s["ground_truth"] else ("trajectory", "gps", "times"))]
    if not files or not all(f.is_file() for f in files):
        pytest.skip(f"{folder.name}: its trajectories or ground truth are not committed beside it")
    checked = 0
    for method, k, seed in runs:
        for n, s in seed["sequences"].items():
            if s["ground_truth"] is None:
                out = tmp_path / f"{slug(method)}_{k}_{n}"
                assert main(["metrics", "--gps", str(folder / s["gps"]), "--est", str(folder / s["trajectory"]),
                             "--times", str(folder / s["times"]), "--out", str(out), "--no-plots"]) == 0
                got = json.loads((out / "gps_metrics.json").read_text())[Path(s["trajectory"]).stem]
                for key in ("rmse_m", "median_m", "max_m", "scale"):
                    assert got[key] == pytest.approx(s[f"gps_{key}"], rel=1e-9), (method, k, n, key)
                    checked += 1
                continue
            pair = load_pair(n, folder / s["ground_truth"], folder / s["trajectory"], "kitti", "kitti", "devkit")
            got = evaluate_sequences([pair])[0]["sequences"][n]
            for key in ("t_err_pct", "r_err_deg_per_m", "ate_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg"):
                if s.get(key) is not None:
                    assert got[key] == pytest.approx(s[key], rel=1e-9), (method, k, n, key)
                    checked += 1
    assert checked


def test_factors_weigh_each_pair_of_rows_by_their_seeds_spreads(tmp_path):
    """A plan's factors: each line gives both rows' average t_err with its spread and the difference;
    the closing sentence names the factor that lowers the error most beyond the spreads, and one that
    raises it; a factor naming no row of the plan is refused by name."""
    from clvo.experiments.plan import Factor
    from clvo.experiments.report import factor_lines

    def row(mean, std, seeds=3):
        return {"seeds": {str(i): {} for i in range(seeds)}, "mean": {"avg": {"t_err_pct": mean}}, "std": {"avg": {"t_err_pct": std}}}

    results = {"methods": {"A": row(5.0, 0.5), "B": row(10.0, 1.0), "C": row(6.0, 2.0), "D": {"seeds": {}, "mean": {"avg": {}}, "std": {"avg": {}}}}}
    lines, close = factor_lines(results, [Factor("prior", "A", "B"), Factor("cascade", "A", "C"), Factor("freezing", "B", "A"),
                                          Factor("curriculum", "D", "A")])
    assert lines[0] == "prior: A 5.00 ± 0.50 % (3 seeds) against B 10.00 ± 1.00 % (3 seeds), 5.00 % (50 %) lower with it; the seeds' spreads do not overlap"
    assert lines[1].endswith("1.00 % (17 %) lower with it; the seeds' spreads overlap")
    assert "higher with it" in lines[2] and "not measured" in lines[3]
    assert close == "Of these, prior lowers the average t_err most (5.00 %, beyond the seeds' spreads). It rises beyond the spreads with freezing."
    _, close = factor_lines(results, [Factor("freezing", "B", "A"), Factor("cascade", "A", "C")])
    assert close == "No factor lowers the error beyond the seeds' spreads. It rises beyond the spreads with freezing."
    _, close = factor_lines(results, [Factor("cascade", "A", "C")])
    assert close == "No factor moves the error beyond the seeds' spreads."
    plan = tmp_path / "p.yaml"
    plan.write_text("data: {root: r, train: ['00'], val: ['01'], test: ['02']}\nmethods: [{name: mean motion, kind: mean-motion}]\n"
                    "factors: [{factor: prior, with: mean motion, without: DeepVO}]\n")
    with pytest.raises(ValueError, match="factor 'prior': needs a name and two different methods of the plan"):
        load_plan(plan)


def test_factors_compare_rows_seed_by_seed_where_they_share_seeds():
    """Rows of one plan with the same seed draw the same sub-trajectories, so a factor also gives the
    seed-by-seed differences: here A is lower on seeds 0 and 2 (by 2 and 4) and higher on seed 1
    (by 1), mean 1.67, sd 2.52; seed 3, which only A has, is left out; one shared seed gives nothing."""
    from clvo.experiments.plan import Factor
    from clvo.experiments.report import factor_lines

    def row(per_seed):
        v = list(per_seed.values())
        seeds = {k: {"avg": {"t_err_pct": t}} for k, t in per_seed.items()}
        return {"seeds": seeds, "mean": {"avg": {"t_err_pct": float(np.mean(v))}}, "std": {"avg": {"t_err_pct": float(np.std(v, ddof=1))}}}

    results = {"methods": {"A": row({"0": 5.0, "1": 7.0, "2": 4.0, "3": 100.0}), "B": row({"0": 7.0, "1": 6.0, "2": 8.0}),
                           "C": row({"0": 6.0, "5": 9.0})}}
    lines, _ = factor_lines(results, [Factor("f", "A", "B"), Factor("g", "A", "C")])
    assert lines[0].endswith("; seed by seed (paired: the same seed draws the same sub-trajectories) lower with it on 2 of 3, 1.67 ± 2.52 % lower on average")
    assert "seed by seed" not in lines[1]
    lines, _ = factor_lines(results, [Factor("h", "B", "A")])
    assert lines[0].endswith("lower with it on 1 of 3, 1.67 ± 2.52 % higher on average")


def test_publish_copies_every_file_results_json_names(reproduced, tmp_path, capsys):
    """--publish: the report, figures, and each trajectory and rendered ground truth it was scored
    against, byte for byte, every path in the copied results.json relative to it and inside it."""
    plan, out, results = reproduced
    dest = tmp_path / "docs" / "tiny"
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--collect", "--publish", str(dest), "--no-progress"]) == 0
    published, named = json.loads((dest / "results.json").read_text()), 0
    for name, entry in published["methods"].items():
        for seed, res in entry["seeds"].items():
            for seq, s in res["sequences"].items():
                for key in ("trajectory", "ground_truth"):
                    if s.get(key):
                        assert not Path(s[key]).is_absolute() and not s[key].startswith("..")
                        original = out / results["methods"][name]["seeds"][seed]["sequences"][seq][key]
                        assert (dest / s[key]).read_bytes() == original.read_bytes()
                        named += 1
    assert named >= 8 and sorted(p.name for p in (dest / "ground_truth").iterdir()) == ["03.txt", "04.txt"]
    logs = sorted(p.relative_to(out) for p in out.glob("runs/*/seed*/test/*_log.csv"))  # a classical run's per-frame logs
    assert logs and all((dest / p).read_bytes() == (out / p).read_bytes() for p in logs)
    assert (dest / "report.md").read_text() == (out / "report.md").read_text() and (dest / "figures" / "fig5_trajectories.png").is_file()
    capsys.readouterr()
    assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--only", "viso2-m-like", "--publish", str(dest)]) != 0
    assert "--publish copies the whole report" in capsys.readouterr().err


def test_publish_leaves_data_clvo_did_not_render_where_it_lies(tmp_path):
    from clvo.experiments.publish import publish

    out, real, synth = tmp_path / "out", tmp_path / "kitti", tmp_path / "synth"
    for root in (real, synth):
        (root / "poses").mkdir(parents=True)
        (root / "poses" / "00.txt").write_text(f"{root.name}\n")
    (synth / "manifest.json").write_text('{"generator": "clvo synth"}')
    (out / "runs" / "a" / "test").mkdir(parents=True)
    (out / "runs" / "a" / "test" / "00.txt").write_text("estimate\n")
    (out / "report.md").write_text("# report\n")

    def results(gt):
        seq = {"trajectory": "runs/a/test/00.txt", "ground_truth": os.path.relpath(gt, out)}
        return {"methods": {"A": {"seeds": {"0": {"sequences": {"00": seq}}}}}}

    (out / "results.json").write_text(json.dumps(results(real / "poses" / "00.txt")))
    s = json.loads((publish(out, tmp_path / "pub") / "results.json").read_text())["methods"]["A"]["seeds"]["0"]["sequences"]["00"]
    assert s["trajectory"] == "runs/a/test/00.txt" and (tmp_path / "pub" / s["ground_truth"]).resolve() == (real / "poses" / "00.txt").resolve()
    assert not (tmp_path / "pub" / "ground_truth").exists()
    (out / "results.json").write_text(json.dumps(results(synth / "poses" / "00.txt")))
    s = json.loads((publish(out, tmp_path / "pub") / "results.json").read_text())["methods"]["A"]["seeds"]["0"]["sequences"]["00"]
    assert s["ground_truth"] == "ground_truth/00.txt" and (tmp_path / "pub" / "ground_truth" / "00.txt").read_text() == "synth\n"
    both = results(synth / "poses" / "00.txt")
    (tmp_path / "synth2" / "poses").mkdir(parents=True)
    (tmp_path / "synth2" / "manifest.json").write_text('{"generator": "clvo synth"}')
    (tmp_path / "synth2" / "poses" / "00.txt").write_text("other\n")
    both["methods"]["B"] = results(tmp_path / "synth2" / "poses" / "00.txt")["methods"]["A"]
    (out / "results.json").write_text(json.dumps(both))
    with pytest.raises(ValueError, match="would both be published"):
        publish(out, tmp_path / "pub")


def test_a_learned_run_records_what_it_trained_on(reproduced):
    """done.json and results.json say which processor, how many threads and which GPU trained each
    learned run (the same seed trains other weights on another CPU); classical rows say nothing."""
    import torch

    _, out, results = reproduced
    done = json.loads((out / "runs" / "deepvo_ga-cl" / "seed0" / "done.json").read_text())
    assert done["trained_on"]["cpu"] and done["trained_on"]["threads"] >= 1
    assert done["trained_on"]["gpu"] == (torch.cuda.get_device_name(0) if torch.cuda.is_available() else None)
    assert results["methods"]["DeepVO (GA-CL)"]["seeds"]["0"]["trained_on"] == done["trained_on"]
    assert results["methods"]["VISO2-M-like"]["seeds"]["0"]["trained_on"] is None
