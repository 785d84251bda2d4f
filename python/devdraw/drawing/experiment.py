"""One run of paper 1 (one arm, one seed): body babbling, the self-model, incremental imitation
and the measurements, as the phases of :class:`DrawingExperiment`::

    exp = DrawingExperiment(DrawingConfig(arm="right", seed=0))
    exp.babble()              # Phase 1 data (Babbling)
    exp.train_self_model()    # Phase 1 training -> DrawingAgent
    exp.imitate()             # Phase 2, Steps 1-7 -> list[RoundResult]
    exp.analyze()             # Cs0 PCA, Cs grid of babbling (CsAnalysis)
    exp.result()              # everything as a RunResult

(``exp.run()`` does all of it, and the association check.) Many runs and the run folder:
:mod:`devdraw.drawing.runs`; Table II and the reports: :mod:`devdraw.drawing.report`.

Seeds: every random stream of a run comes from its ``seed`` s and a name
(:func:`devdraw.seeds.derive_seed`), so no stream of one run is another's or another run's:

- babbling: its targets from s, its motor noise from ``derive_seed(s, "motor")``;
- the self-model's initial weights: s (the MTRNN's own generator);
- the association check: fresh babbling from ``derive_seed(s, "association", "babbling")``, the
  untrained control network from ``derive_seed(s, "association", "untrained network")``;
- the demonstrations' noise: ``derive_seed(s, "demonstration", <shape>)``;
- imitation: i = ``derive_seed(s, "imitation")``; round r draws with ``derive_seed(i, "round", r)``,
  whose ``derive_seed(·, "execution", k)`` seeds the motor noise of the k-th shape's execution.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from devdraw._checks import need_stage
from devdraw.arm import MotorModel, NaoArm, PenTablet
from devdraw.drawing import analysis
from devdraw.drawing.babbling import Babbling, babble, joint_box
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.imitation import DrawingAgent, RoundResult, incremental_imitation
from devdraw.drawing.normalize import Normalizer
from devdraw.drawing.results import AssociationCheck, CsAnalysis, RoundRecord, RunResult
from devdraw.drawing.shapes import SHAPES, Region, demonstrations, fit_to_arm
from devdraw.mtrnn import MTRNN
from devdraw.seeds import derive_seed

__all__ = ["DrawingExperiment"]


class DrawingExperiment:
    """One run of paper 1 for one arm and seed; see the module docstring. Each phase sets the
    attributes named in its docstring and runs the phases before it if they have not run."""

    arm_: NaoArm
    motor_: MotorModel
    tablet_: PenTablet
    babbling_: Babbling
    x_: np.ndarray
    mask_: np.ndarray
    train_loss_: list[float]
    agent_: DrawingAgent
    association_: AssociationCheck
    region_: Region
    demos_: dict[str, np.ndarray]
    rounds_: list[RoundResult]
    analysis_: CsAnalysis

    def __init__(self, config: DrawingConfig | None = None) -> None:
        self.config = config or DrawingConfig()
        self.timings_: dict[str, float] = {}

    # --- Phase 1 -------------------------------------------------------------------------------

    def build_body(self) -> tuple[NaoArm, MotorModel, PenTablet]:
        """(arm, motor, tablet) of this run (sets ``arm_``, ``motor_``, ``tablet_``)."""
        c = self.config
        c.validate()
        self.arm_ = c.nao_arm()
        self.motor_ = c.motor_model()
        self.tablet_ = c.pen_tablet()
        return self.arm_, self.motor_, self.tablet_

    def babble(self) -> Babbling:
        """Phase 1 data: body babbling seeded by the run's seed (sets ``babbling_``)."""
        if not hasattr(self, "arm_"):
            self.build_body()
        t0 = time.perf_counter()
        self.babbling_ = babble(
            self.arm_, self.config.babbling, motor=self.motor_, tablet=self.tablet_, seed=self.config.seed
        )
        self._time("babble", t0)
        return self.babbling_

    def normalizer(self) -> Normalizer:
        """Joints scaled by their limits (or the babbling box), the pen by the tablet's active area."""
        self._need("tablet_", "build_body()")
        t = self.tablet_
        joints = (
            self.arm_.limits if self.config.joint_scaling == "limits" else joint_box(self.arm_, self.config.babbling, t)
        )
        return Normalizer.for_arm(joints, (t.x_range[0], t.y_range[0]), (t.x_range[1], t.y_range[1]))

    def new_network(self, n_sequences: int, *, seed: int | None = None) -> MTRNN:
        """An untrained drawing-preset MTRNN with ``n_sequences`` initial states, initialised by
        ``seed`` (default the run's seed)."""
        c = self.config
        return MTRNN(
            c.network, n_sequences, seed=c.seed if seed is None else seed, n_threads=c.n_threads, dtype=c.dtype
        )

    def train_self_model(self, *, progress: bool = False) -> DrawingAgent:
        """Phase 1 training: the MTRNN learns babbling (sets ``agent_``, ``x_``, ``mask_``,
        ``train_loss_``)."""
        if not hasattr(self, "babbling_"):
            self.babble()
        c = self.config
        t0 = time.perf_counter()
        norm = self.normalizer()
        self.x_, self.mask_ = self.babbling_.dataset(norm)
        net = self.new_network(len(self.x_))
        net.fit(
            self.x_,
            mask=self.mask_,
            closed_loop=c.train_closed_loop,
            n_updates=int(c.train_updates),
            optimizer=c.optimizer,
            progress=progress,
        )
        self.train_loss_ = [float(v) for v in net.history_]
        self.agent_ = DrawingAgent(
            net, norm, self.arm_, motor=self.motor_, tablet=self.tablet_, recognition=c.recognition
        )
        self._time("train", t0)
        return self.agent_

    def association_check(self, *, n_sequences: int = 8) -> AssociationCheck:
        """Recognition on ``n_sequences`` of fresh babbling (not trained on): from the pen
        channels only, how well do the recognized states generate the joints that drew them?
        Compared with the same recognition through an untrained network (sets ``association_``)."""
        self._need("agent_", "train_self_model()")
        c = self.config
        fresh_cfg = replace(c.babbling, n_sequences=max(1, int(n_sequences)))
        fresh = babble(
            self.arm_,
            fresh_cfg,
            motor=self.motor_,
            tablet=self.tablet_,
            seed=derive_seed(c.seed, "association", "babbling"),
        )
        norm = self.agent_.normalizer
        x, mask, joints = analysis.association_data(fresh, norm)
        untrained = self.new_network(1, seed=derive_seed(c.seed, "association", "untrained network"))
        self.association_ = AssociationCheck(
            n_sequences=len(x),
            trained=analysis.association_errors(self.agent_.net, x, mask, joints, norm, c.recognition),
            untrained=analysis.association_errors(untrained, x, mask, joints, norm, c.recognition),
        )
        return self.association_

    # --- Phase 2 -------------------------------------------------------------------------------

    def region(self) -> Region:
        """The largest disc the arm reaches on the tablet (shapes are sized to it)."""
        if not hasattr(self, "region_"):
            self._need("arm_", "build_body()")
            self.region_ = fit_to_arm(self.arm_, self.tablet_)
        return self.region_

    def demonstrations(self) -> dict[str, np.ndarray]:
        """Step 1: the six shown shapes (name -> (demo_steps, 2) metres)."""
        c = self.config
        reg = self.region()
        # "mirrored": the left arm draws the mirror images of the right arm's shapes.
        start = ("mirrored" if c.arm == "left" else "top") if c.demo_start == "mirrored" else c.demo_start
        return demonstrations(
            SHAPES,
            center=reg.center,
            radius=c.shape_scale * reg.radius,
            n_steps=c.demo_steps,
            speed=c.demo_speed,
            noise=c.demo_noise,
            seed=c.seed,
            start=start,
        )

    def imitate(self, *, on_round: Callable[[RoundResult], object] | None = None) -> list[RoundResult]:
        """Phase 2: Steps 1-7 for ``config.rounds`` rounds (sets ``demos_``, ``rounds_``)."""
        if not hasattr(self, "agent_"):
            self.train_self_model()
        t0 = time.perf_counter()
        self.demos_ = self.demonstrations()
        self.rounds_ = incremental_imitation(
            self.agent_,
            self.demos_,
            self.x_,
            self.mask_,
            rounds=int(self.config.rounds),
            retrain=self.config.retrain,
            seed=derive_seed(self.config.seed, "imitation"),
            on_round=on_round,
        )
        self._time("imitate", t0)
        return self.rounds_

    # --- measurements --------------------------------------------------------------------------

    def analyze(self, *, bins: int = 24) -> CsAnalysis:
        """Cs space (Figs. 7 and 8) with the final model (sets ``analysis_``); see
        :func:`devdraw.drawing.analysis.cs_analysis`."""
        self._need("rounds_", "imitate()")
        self.analysis_ = analysis.cs_analysis(
            self.rounds_, self.agent_.net, self.x_, self.mask_, closed_loop=self.config.train_closed_loop, bins=bins
        )
        return self.analysis_

    # --- everything ----------------------------------------------------------------------------

    def run(self, *, progress: bool = False, on_round: Callable[[RoundResult], object] | None = None) -> RunResult:
        """All phases; returns :meth:`result`."""
        self.build_body()
        self.babble()
        self.train_self_model(progress=progress)
        t0 = time.perf_counter()
        self.association_check()
        self._time("association_check", t0)
        self.imitate(on_round=on_round)
        t0 = time.perf_counter()
        self.analyze()
        self._time("analyze", t0)
        return self.result()

    def result(self) -> RunResult:
        """The run as a :class:`~devdraw.drawing.results.RunResult` (after :meth:`imitate`)."""
        self._need("rounds_", "imitate()")
        return RunResult(
            config=self.config,
            region=self.region(),
            babbling_reading=self.babbling_.sequences()[1],
            babbling_stats=analysis.babbling_stats(self.babbling_, self.arm_, self.tablet_),
            train_loss=self.train_loss_,
            association=getattr(self, "association_", None),
            rounds=[RoundRecord.of(r) for r in self.rounds_],
            analysis=getattr(self, "analysis_", None),
            timings=dict(self.timings_),
        )

    def _need(self, attribute: str, call: str) -> None:
        """Raise :class:`~devdraw.StageError` naming ``call`` if the stage that sets ``attribute``
        has not run."""
        need_stage(hasattr(self, attribute), "DrawingExperiment", call, alternative="run()")

    def _time(self, name: str, t0: float) -> None:
        self.timings_[name] = self.timings_.get(name, 0.0) + time.perf_counter() - t0
