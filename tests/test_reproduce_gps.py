"""The Malaga experiment's path through ``clvo reproduce``: a model trained on one recording runs
without fine-tuning on another that has no ground truth (a Malaga-layout extract, converted by
``clvo convert``), and every row is measured against the GPS track as ``clvo metrics --gps``."""

import json

import pytest

from clvo.cli.main import main
from clvo.synth.generate import generate_dataset, preset_config
from clvo.synth.malaga import write_malaga_extract

from .helpers import tiny_budget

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
    tree = write_malaga_extract(d / "other", "00", d / "malaga-urban-dataset-extract-03", gps_noise_m=0.3)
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


RENDERED = """
name: rendered-malaga
data:
  root: {root}
  train: ["00"]
  val: ["01"]
  test: ["03", "09"]
  test_root: {test_root}
  test_synth: {{preset: randomized, seed: 3, stereo: {stereo}, frames: 32, size: 192x256, layout: malaga,
               gps_noise_m: {noise}, gps_hz: {hz}, sequences: ["03", "09"]}}
table: gps
methods:
  - {{name: VISO2-S-like, kind: stereo, group: classical}}
"""


def test_a_rendered_test_recording_reaches_the_test_as_a_converted_malaga_extract(tmp_path):
    """``data.test_synth`` with ``layout: malaga``: each sequence is rendered, written as a Malaga
    extract and converted back; the test root then holds frames cropped to KITTI's aspect and a GPS
    track at the plan's rate that is the rendered truth's positions (east, north, up = camera x, z,
    -y), not poses."""
    import numpy as np

    from clvo.cli.reproduce import render_if_missing
    from clvo.experiments.plan import load_plan
    from clvo.io import read_kitti_poses

    for noise, hz in ((0.0, 1.0), (2.0, 2.0)):
        d = tmp_path / f"noise{noise:g}"
        plan_file = d / "plan.yaml"
        d.mkdir()
        plan_file.write_text(RENDERED.format(root=d / "train", test_root=d / "test", stereo="true", noise=noise, hz=hz))
        plan = load_plan(plan_file)
        render_if_missing(plan, _training_root(d), progress=False)
        for name in ("03", "09"):
            seq = d / "test" / "sequences" / name
            assert len(list((seq / "image_2").glob("*.png"))) == len(list((seq / "image_3").glob("*.png"))) == 32
            assert not (d / "test" / "poses" / f"{name}.txt").exists()
            h, w = json.loads((seq / "convert.json").read_text())["size"]
            assert (h, w) == (round(256 / (1241 / 376)), 256)
            gps = np.loadtxt(d / "test" / "gps" / f"{name}.txt")
            truth = read_kitti_poses(d / "test" / "rendered" / "poses" / f"{name}.txt").poses
            assert len(gps) == 3 * hz + 1 and np.allclose(np.diff(gps[:, 0]), 1 / hz)  # 3.2 s of frames at 10 Hz: fixes up to 3 s
            enu = truth[:: round(10 / hz)][:, [0, 2, 1], 3] * [1, 1, -1]
            err = gps[:, 1:] - (enu - enu[0])
            if noise == 0:
                assert np.abs(err).max() < 1e-3
            else:
                assert 0.5 < np.std(err) < 5  # relative to the first fix, itself noisy
    a, b = (np.loadtxt(tmp_path / f"noise{n}" / "test" / "gps" / "03.txt") for n in ("0", "2"))
    assert not np.allclose(a[:, 1:], b[::2, 1:], atol=0.1)


def _training_root(d):
    """A training root that already holds its two sequences, so that only the test recording renders."""
    generate_dataset(d / "train", preset_config("demo", ["00", "01"], 8, seed=1, height=64, width=192), progress=False)
    return str(d / "train")


def test_a_rendered_malaga_recording_must_be_stereo_and_have_a_test_root(tmp_path):
    from clvo.experiments.plan import load_plan

    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(RENDERED.format(root=tmp_path / "train", test_root=tmp_path / "test", stereo="false", noise=1.0, hz=1))
    with pytest.raises(ValueError, match="stereo"):
        load_plan(plan_file)
    plan_file.write_text(RENDERED.format(root=tmp_path / "train", test_root="", stereo="true", noise=1.0, hz=1).replace("  test_root: \n", ""))
    with pytest.raises(ValueError, match="test_root"):
        load_plan(plan_file)
    plan_file.write_text(RENDERED.format(root=tmp_path / "train", test_root=tmp_path / "test", stereo="true", noise=1.0, hz=0))
    with pytest.raises(ValueError, match="gps_hz must be positive"):
        load_plan(plan_file)
