"""The Malaga experiment's path through ``clvo reproduce``: a model trained on one recording runs
without fine-tuning on another that has no ground truth (a Malaga-layout extract, converted by
``clvo convert``), and every row is measured against the GPS track as ``clvo metrics --gps``."""

import json

import pytest

from clvo.cli.main import main
from clvo.synth.generate import generate_dataset, preset_config

from .helpers import malaga_tree_from_kitti, tiny_budget

pytestmark = pytest.mark.xdist_group("reproduce_gps")  # one worker builds the module's fixture, not both

# As the Malaga plan: the test recording's sequence 03 is another recording than the training root's 03.
PLAN = """
name: tiny-malaga
data:
  root: {root}
  train: ["00", "01", "03"]
  val: ["02"]
  test: ["03"]
  test_root: {test_root}
  synth: {{preset: demo, seed: 5, stereo: false, frames: 150, size: 64x192, sequences: ["00", "01", "02", "03"]}}
table: gps
seeds: [0]
{budget}methods:
  - {{name: DeepVO, config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}}
  - {{name: VISO2-S-like, kind: stereo, group: classical}}
  - {{name: mean motion, kind: mean-motion, group: reference}}
compare: [VISO2-S-like, DeepVO]
"""


@pytest.fixture(scope="module")
def transferred(tmp_path_factory):
    d = tmp_path_factory.mktemp("malaga")
    generate_dataset(d / "other", preset_config("demo", ["00"], 120, stereo=True, seed=77), progress=False)
    tree = malaga_tree_from_kitti(d / "other", "00", d / "malaga-urban-dataset-extract-03")
    assert main(["convert", "--from", "malaga", str(tree), "--out", str(d / "malaga-kitti"), "--sequence", "03", "--no-progress"]) == 0
    plan = d / "plan.yaml"
    plan.write_text(PLAN.format(root=d / "data", test_root=d / "malaga-kitti", budget=tiny_budget(d / "cache")))
    assert main(["reproduce", "--plan", str(plan), "--out", str(d / "out"), "--no-progress"]) == 0
    return d, json.loads((d / "out" / "results.json").read_text())


def test_rows_are_measured_against_gps_as_clvo_metrics_does(transferred, tmp_path):
    d, results = transferred
    for name in ("DeepVO", "VISO2-S-like", "mean motion"):
        s = results["methods"][name]["seeds"]["0"]["sequences"]["03"]
        assert s["ground_truth"] is None and s["t_err_pct"] is None
        out = tmp_path / name.replace(" ", "_")
        files = {k: str(d / "out" / s[k]) for k in ("gps", "trajectory", "times")}  # relative to results.json's folder
        assert main(["metrics", "--gps", files["gps"], "--est", files["trajectory"], "--times", files["times"], "--out", str(out), "--no-plots"]) == 0
        ref = json.loads((out / "gps_metrics.json").read_text())["03"]
        assert s["gps_rmse_m"] == ref["rmse_m"] and s["gps_median_m"] == ref["median_m"]
    rmse = {n: results["methods"][n]["mean"]["avg"]["gps_rmse_m"] for n in ("VISO2-S-like", "mean motion")}
    assert rmse["VISO2-S-like"] < 1.5  # 0.3 m GPS noise; stereo VO on rendered streets drifts little over 12 s
    assert rmse["VISO2-S-like"] < rmse["mean motion"]
    assert results["data"]["test_root"] == str(d / "malaga-kitti")


def test_the_report_says_gps_not_ground_truth_and_draws_fig7(transferred):
    d, _ = transferred
    report = (d / "out" / "report.md").read_text()
    assert "RMSE to GPS (m)" in report and "not errors" in report and "t_err (%)" not in report
    assert "another recording" in report
    assert (d / "out" / "figures" / "fig7_gps.png").read_bytes()[:4] == b"\x89PNG"


def test_missing_test_recording_says_to_convert_it(tmp_path, capsys):
    plan = tmp_path / "plan.yaml"
    plan.write_text(PLAN.format(root=tmp_path / "data", test_root=tmp_path / "absent", budget=tiny_budget(tmp_path / "cache")))
    assert main(["reproduce", "--plan", str(plan), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "clvo convert --from malaga" in err and "03" in err


def test_baseline_runs_on_the_malaga_layout_directly(transferred, tmp_path, capsys):
    """``clvo baseline stereo --from malaga``: the same recording without converting it first (cropped
    to KITTI's aspect as the reader says), close to GPS as the reproduced row."""
    d, results = transferred
    tree = d / "malaga-urban-dataset-extract-03"
    assert main(["baseline", "stereo", "--from", "malaga", str(tree), "--name", "03", "--out", str(tmp_path)]) == 0
    row = results["methods"]["VISO2-S-like"]["seeds"]["0"]["sequences"]["03"]
    assert main(["metrics", "--gps", str(d / "out" / row["gps"]), "--est", str(tmp_path / "03.txt"), "--times", str(d / "out" / row["times"]),
                 "--out", str(tmp_path / "m"), "--no-plots"]) == 0
    direct = json.loads((tmp_path / "m" / "gps_metrics.json").read_text())["03"]["rmse_m"]
    assert direct == pytest.approx(row["gps_rmse_m"], abs=0.1)
