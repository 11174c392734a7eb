"""The curriculum on scripted validation losses, and the paper's presets."""

from pathlib import Path

import numpy as np
import pytest

from clvo.curriculum import Curriculum, Stage, preset


def test_presets_hold_the_papers_numbers():
    assert [(s.alpha, s.window) for s in preset("ga-cl")] == [(1.0, 2), (0.5, 2), (0.1, 2)]
    assert [(s.alpha, s.window) for s in preset("anti")] == [(0.1, 2), (0.5, 2), (1.0, 2)]
    assert {s.alpha for s in preset("relative")} == {1.0}
    assert {(s.alpha, s.window) for s in preset("bounded", window=3)} == {(0.5, 2)}
    assert all(s.max_epochs == 200 for s in preset("ga-cl"))  # "can extend to 200 epochs for each stage"
    assert [s.window for s in preset("ga-cl", window=3)] == [3, 3, 3]
    with pytest.raises(ValueError, match="curriculum must be one of"):
        preset("easy")


def test_switches_after_patience_epochs_without_improvement():
    c = Curriculum([Stage(1.0, 2, max_epochs=50, patience=2), Stage(0.5, 2, 50, 2), Stage(0.1, 2, 50, 2)])
    script = [5.0, 4.0, 4.5, 4.2,  # stage 0: best 4.0 at epoch 2, two epochs without improvement
              9.0, 8.0, 8.0, 8.5,  # stage 1: its own best (8.0); equal is no improvement
              3.0, 2.0, 2.5, 2.6]  # stage 2: then finished
    events = [c.update(v) for v in script]
    assert [e["advance"] for e in events] == [False, False, False, True, False, False, False, True, False, False, False, False]
    assert events[-1]["finished"] and c.finished
    assert [h["stage"] for h in c.history] == [0] * 4 + [1] * 4 + [2] * 4
    assert c.alpha == 0.1


def test_switches_at_max_epochs_and_restores_state():
    c = Curriculum([Stage(1.0, 2, max_epochs=3, patience=10), Stage(0.5, 3, 3, 10)])
    for v in (3.0, 2.0, 1.0):
        e = c.update(v)
    assert e["advance"] and c.stage == 1 and c.window == 3
    c.update(4.0)
    saved = c.state_dict()
    back = Curriculum.from_state(saved)
    assert back == c and back.epoch_in_stage == 1 and back.best_loss == 4.0


def test_validating_every_few_epochs_counts_the_epochs_between():
    """Validated every 2 epochs: a stage of at most 5 epochs ends at the validation after its 6th
    (stages end at a validation), and patience 4 is two validations without improvement."""
    c = Curriculum([Stage(1.0, 2, max_epochs=5, patience=10), Stage(0.5, 2, max_epochs=50, patience=4)])
    assert [c.update(v, epochs=2)["advance"] for v in (3.0, 2.0, 1.0)] == [False, False, True]
    assert c.history[-1]["epoch_in_stage"] == 6 and c.stage == 1
    events = [c.update(v, epochs=2) for v in (4.0, 3.0, 3.5, 3.2)]
    assert [e["finished"] for e in events] == [False, False, False, True]
    assert c.epoch_in_stage == 8 and c.since_best == 4


def test_alpha_ramps_between_stages():
    c = Curriculum([Stage(1.0, 2, 1, 5), Stage(0.5, 2, 10, 5)], ramp_epochs=4)
    c.update(1.0)
    ramp = []
    for v in (5.0, 4.0, 3.0, 2.0, 1.0):
        ramp.append(c.alpha)
        c.update(v)
    assert ramp == pytest.approx([0.9, 0.8, 0.7, 0.6, 0.5])


def test_patience_counts_only_at_the_stages_own_alpha():
    """While alpha ramps, validation losses belong to other objectives: a stage with patience 2
    must not end during a 4-epoch ramp however its losses move, and its best is from its alpha."""
    c = Curriculum([Stage(1.0, 2, 1, 2), Stage(0.5, 2, 20, 2), Stage(0.1, 2, 20, 2)], ramp_epochs=4)
    c.update(1.0)
    assert c.stage == 1
    for v in (1.0, 2.0, 3.0, 4.0):  # ramping, worse every epoch
        assert c.alpha != 0.5
        step = c.update(v)
        assert not step["advance"] and not step["improved"]
    assert c.alpha == 0.5 and c.stage == 1 and c.best_loss == float("inf")
    assert c.update(9.0)["improved"] and c.best_loss == 9.0  # the first loss at alpha 0.5 is the stage's first best
    c.update(9.5)
    assert c.update(9.7)["advance"] and c.stage == 2


def test_run_config_defaults_overrides_and_errors(tmp_path):
    from clvo.training.config import load_config

    cfg = load_config(None, ["model.size=tiny", "curriculum=anti", "data.train=[00,01]", "loss.zeta=0.001"])
    assert (cfg.model.height, cfg.model.width, cfg.model.lstm_hidden) == (64, 192, 256)
    assert cfg.curriculum.preset == "anti" and cfg.data.train == ["00", "01"] and cfg.loss.zeta == 0.001
    paper = load_config()
    assert (paper.lr, paper.model.dropout, paper.loss.delta, paper.loss.zeta, paper.data.per_sequence) == (1e-3, 0.2, 1.0, 100.0, 10)
    assert paper.curriculum.preset == "ga-cl" and paper.curriculum.window == 2 and paper.curriculum.max_epochs == 200
    with pytest.raises(ValueError, match="data.rooot"):
        load_config(None, ["data.rooot=x"])
    with pytest.raises(ValueError, match="lr"):
        load_config(None, ["lr=fast"])
    with pytest.raises(FileNotFoundError, match="no such config file"):
        load_config(str(tmp_path / "missing.yaml"))
    kitti = load_config("configs/clvo_kitti.yaml")
    assert kitti.model.size == "full"
    demo = load_config("configs/clvo_demo.yaml")
    assert demo.flownet2_css == "weights/flownet2css_tiny_synth.pth.tar" and Path(demo.flownet2_css).is_file()
    assert load_config("configs/clvo_demo.yaml", ["flownet2_css="]).flownet2_css == ""  # from scratch


PAPER_TEST = {"03", "04", "05", "06", "07", "10"}


@pytest.mark.parametrize("path", [None, "configs/clvo_kitti.yaml", "configs/deepvo_kitti.yaml", "configs/clvo_demo.yaml",
                                  "configs/deepvo_demo.yaml", "configs/clvo_human.yaml"])
def test_no_config_validates_on_its_test_sequences(path):
    """Validation switches stages, restores stage-best weights and picks best.ckpt: it must never
    see a test sequence. KITTI validates on the last tenth of its training sequences and tests on
    the paper's 03-07 and 10; the synthetic configs have test sequences of their own."""
    from clvo.training.config import load_config

    cfg = load_config(path)
    assert cfg.data.test and not set(cfg.data.test) & (set(cfg.data.train) | set(cfg.data.val))
    if path is None or "kitti" in path:
        assert set(cfg.data.test) == PAPER_TEST and not cfg.data.val and cfg.data.val_from_train == pytest.approx(0.1)


def test_a_test_sequence_in_validation_is_refused():
    from clvo.training.config import load_config

    with pytest.raises(ValueError, match=r"test sequences \['05'\]"):
        load_config(None, ["data.val=[05]"])


def test_validation_tails_are_never_trained_on():
    from clvo.training.data import split_tails
    from clvo.training.subtrajectories import SequenceData

    n = 100
    frames = np.arange(n, dtype=np.uint8)[:, None, None, None] * np.ones((1, 2, 2, 3), np.uint8)
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, 2, 3] = np.arange(n)
    from clvo.training.subtrajectories import relative_targets

    heads, tails = split_tails([SequenceData("00", frames, relative_targets(poses), poses)], 0.1)
    h, t = heads[0], tails[0]
    assert t.name == "00-tail" and len(t.frames) == 10 and len(h.frames) == 90
    assert not set(h.frames[:, 0, 0, 0]) & set(t.frames[:, 0, 0, 0])
    assert len(h.targets) == len(h.frames) - 1 and len(t.targets) == len(t.frames) - 1
    np.testing.assert_array_equal(t.poses, poses[90:])


def test_alphas_replace_the_preset_stages():
    from clvo.curriculum.schedule import preset

    stages = preset("ga-cl", window=3, max_epochs=7, patience=2, alphas=[0.25])
    assert [(s.alpha, s.window, s.max_epochs, s.patience) for s in stages] == [(0.25, 3, 7, 2)]
    assert [s.alpha for s in preset("ga-cl", alphas=[])] == [1.0, 0.5, 0.1]
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        preset("ga-cl", alphas=[1.5])
