"""Curriculum stages and the rule that moves between them.

A stage is (alpha, w, max_epochs, patience). The next stage starts when the validation loss has
not improved for ``patience`` epochs, or after ``max_epochs`` epochs in the stage, from the best
weights of the stage so far (the caller restores them when ``update`` says so). Optionally alpha
ramps linearly from the previous stage's value over ``ramp_epochs`` epochs; validation losses
at other alphas do not compare with the stage's, so patience and the stage best count only from
the first epoch at the stage's own alpha.
"""

from dataclasses import asdict, dataclass, field


@dataclass
class Stage:
    alpha: float
    window: int
    max_epochs: int = 200
    patience: int = 10


def preset(name: str, window: int = 2, max_epochs: int = 200, patience: int = 10, alphas: list[float] | None = None) -> list[Stage]:
    """The paper's schedules: ``ga-cl`` alpha 1 -> 0.5 -> 0.1 (KITTI, w = 2), ``anti`` the same
    stages reversed, ``relative`` alpha = 1 throughout, ``bounded`` w = 2 and alpha = 0.5
    throughout (the ablation of the paper's GA-CL figure). ``alphas`` replaces the preset's
    stages with one stage per value (``[0.0]`` .. ``[1.0]``: the first-stage sweep of Fig. 2)."""
    table = {"ga-cl": (1.0, 0.5, 0.1), "anti": (0.1, 0.5, 1.0), "relative": (1.0, 1.0, 1.0), "bounded": (0.5, 0.5, 0.5)}
    if name not in table:
        raise ValueError(f"curriculum must be one of {sorted(table)}, got {name!r}")
    if alphas:
        if not all(0.0 <= a <= 1.0 for a in alphas):
            raise ValueError(f"curriculum.alphas must lie in [0, 1], got {list(alphas)}")
        return [Stage(float(a), window, max_epochs, patience) for a in alphas]
    w = 2 if name == "bounded" else window
    return [Stage(a, w, max_epochs, patience) for a in table[name]]


PRESETS = ("ga-cl", "anti", "relative", "bounded")


@dataclass
class Curriculum:
    stages: list[Stage]
    ramp_epochs: int = 0
    stage: int = 0
    epoch_in_stage: int = 0
    best_loss: float = float("inf")
    since_best: int = 0
    finished: bool = False
    history: list = field(default_factory=list)

    @property
    def current(self) -> Stage:
        return self.stages[self.stage]

    @property
    def window(self) -> int:
        return self.current.window

    @property
    def alpha(self) -> float:
        """The stage's alpha, or on the way to it while ramping from the previous stage."""
        a = self.current.alpha
        if self.ramp_epochs > 0 and self.stage > 0 and self.epoch_in_stage < self.ramp_epochs:
            prev = self.stages[self.stage - 1].alpha
            return prev + (a - prev) * (self.epoch_in_stage + 1) / (self.ramp_epochs + 1)
        return a

    def update(self, val_loss: float, epochs: int = 1) -> dict:
        """Record the validation loss after ``epochs`` training epochs (more than one where the run
        validates every few epochs: the stage's length and patience still count epochs, and a stage
        ends at a validation). Returns {"improved", "advance", "restore", "finished"}: on ``restore``
        the caller restores the best weights of the stage just ended."""
        ramping = self.alpha != self.current.alpha
        self.epoch_in_stage += epochs
        if ramping:
            self.history.append({"stage": self.stage, "epoch_in_stage": self.epoch_in_stage, "val_loss": val_loss, "improved": False, "ramping": True})
            done = self.epoch_in_stage >= self.current.max_epochs
            return self._end_epoch(done, improved=False)
        improved = val_loss < self.best_loss
        if improved:
            self.best_loss, self.since_best = val_loss, 0
        else:
            self.since_best += epochs
        self.history.append({"stage": self.stage, "epoch_in_stage": self.epoch_in_stage, "val_loss": val_loss, "improved": improved})
        done = self.since_best >= self.current.patience or self.epoch_in_stage >= self.current.max_epochs
        return self._end_epoch(done, improved)

    def _end_epoch(self, done: bool, improved: bool) -> dict:
        advance = done and self.stage + 1 < len(self.stages)
        restore = advance and self.best_loss < float("inf")  # a stage that ended within its ramp has no best of its own
        if done and not advance:
            self.finished = True
        if advance:
            self.stage += 1
            self.epoch_in_stage, self.best_loss, self.since_best = 0, float("inf"), 0
        return {"improved": improved, "advance": advance, "restore": restore, "finished": self.finished}

    def state_dict(self) -> dict:
        return asdict(self)

    @staticmethod
    def from_state(state: dict) -> "Curriculum":
        state = dict(state)
        stages = [Stage(**s) for s in state.pop("stages")]
        return Curriculum(stages, **state)
