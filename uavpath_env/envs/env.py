"""``UAVPath-v0``: the hyper-heuristic improvement loop as a Gymnasium environment."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from uavpath_env.envs.observation import OBS_HIGH, OBS_LOW, OBS_NAMES, write_observation
from uavpath_env.model.cost import Cost, search_model
from uavpath_env.model.datasets import benchmark_scenarios, default_scenario, resolve_scenario
from uavpath_env.model.generators import random_instance, random_scenario
from uavpath_env.model.paths import as_control_points, initial_path
from uavpath_env.model.real_stream import real_instance
from uavpath_env.model.rules import hyper_heuristic_control_points
from uavpath_env.model.scenario import Scenario, ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set
from uavpath_env.model.validation import (
    MAX_BUDGET,
    check_bool,
    check_int,
    check_number,
    check_positive_int,
    check_seed,
    is_int,
)
from uavpath_env.search.acceptance import (
    ACCEPTANCE,
    ACCEPTANCE_PLUS,
    SA_ACCEPT0,
    SA_END_RATIO,
    SA_MIN_WORSE,
    SA_WARMUP,
    SA_WARMUP_MAX,
    check_sa_settings,
    sa_temperature,
)
from uavpath_env.search.heuristics import (
    N_HEURISTICS,
    HeuristicContext,
    Solution,
    propose_evaluate,
)
from uavpath_env.views.view3d import view_html

__all__ = [
    "ACCEPTANCE",
    "MAX_EPISODE_STEPS",
    "NEW_BEST_REWARD",
    "OBS_HIGH",
    "OBS_LOW",
    "OBS_NAMES",
    "REAL_SHARE",
    "REWARDS",
    "STREAMS",
    "StepInfo",
    "UAVPathEnv",
]

#: Reward definitions selectable by name.
REWARDS = ("best_improvement", "current_improvement", "log_best", "new_best")
#: Reward of ``"new_best"`` for a step that improves the best total (DR-ALNS's +5).
NEW_BEST_REWARD = 5.0
#: The ``scenario`` values that draw a new seeded scenario at each reset.
STREAMS = ("random", "stream", "real_stream", "mixed_stream")
#: ``real_share``'s default: the share of real-terrain crops in ``"mixed_stream"``.
REAL_SHARE = 0.5
SELECTION = ("random", "round_robin")
#: ``max_episode_steps`` of ``UAVPath-v0`` (the paper's 1000 iterations).
MAX_EPISODE_STEPS = 1000
_INT_TYPES = frozenset({int, np.int64, np.int32, np.intp})  # actions checked on a fast path

_EMA = 0.1  # weight of the newest step in the per-heuristic statistics


def _solution(pts: np.ndarray, res: np.ndarray, segc: np.ndarray) -> Solution:
    """A :class:`Solution` from a compiled move's points (frozen), result row and segment costs."""
    pts.setflags(write=False)
    return Solution(pts, Cost._from_row(res), segc)


def _scenario_set(scenario: Any) -> ScenarioSet | None:
    """The env's scenario set for its ``scenario`` argument (``None`` for a stream).

    A :class:`Scenario`, a :class:`ScenarioSet`, a benchmark name, a scenario or
    scenario-set file, a list of scenarios, benchmark names or files, ``"random"``,
    ``"stream"``, ``"real_stream"`` or ``"mixed_stream"`` (:data:`STREAMS`) or ``None``
    (the shipped default); anything else raises ``ValueError``.
    """
    if scenario is None:
        return ScenarioSet([default_scenario()], name="default")
    if isinstance(scenario, Scenario):
        return ScenarioSet([scenario], name=scenario.name)
    if isinstance(scenario, ScenarioSet):
        return scenario
    if isinstance(scenario, str) and scenario in STREAMS:
        return None
    if isinstance(scenario, str) and scenario in benchmark_scenarios().names:
        return ScenarioSet([resolve_scenario(scenario)], name=scenario)
    if isinstance(scenario, (str, os.PathLike)):
        if not os.path.exists(scenario):
            resolve_scenario(scenario)  # raises, naming the benchmarks and the file
        return load_scenario_set(scenario)
    if isinstance(scenario, Sequence):
        items = [
            s
            if isinstance(s, Scenario)
            else resolve_scenario(s)
            if isinstance(s, (str, os.PathLike))
            else s
            for s in scenario
        ]
        bad = [type(s).__name__ for s in items if not isinstance(s, Scenario)]
        if bad:
            raise ValueError(
                f"scenario: a list must hold Scenario objects, benchmark names "
                f"or scenario files, got {bad[0]}"
            )
        return ScenarioSet(items)
    raise ValueError(
        f"scenario must be a Scenario, ScenarioSet, benchmark name, file "
        f"path, 'random', 'stream', 'real_stream', 'mixed_stream' or None, "
        f"got {type(scenario).__name__}"
    )


class StepInfo(dict):
    """The ``info`` of a step or reset: a plain ``dict`` whose values are never reused.

    Its values are numbers, strings and arrays made afresh for this info, so a
    deep copy (stable-baselines3's ``DummyVecEnv`` makes one of every info at
    every step) may share them: ``copy.deepcopy`` returns a new dict with the
    same values, which keeps vectorised training fast.
    """

    __slots__ = ()

    def __deepcopy__(self, memo: dict[int, Any]) -> StepInfo:
        return StepInfo(self)


class UAVPathEnv(gym.Env):
    """The improvement loop of the paper's hyper-heuristic (§5.2), one heuristic a step.

    ## Description

    An episode improves one B-spline path over a 3-D terrain (Oz, Topcuoglu &
    Ermis 2012).  It starts from the paper's random initial solution (§5.1.1);
    each step applies one of the twelve low-level heuristics K1–K6, R1–R6
    (SPEC §6) to the current solution, evaluates the candidate with the cost
    model of SPEC §4, and keeps it according to the acceptance criterion.
    A selector — classic or learned — chooses the heuristic.

    ## Action Space

    ``Discrete(12)``: 0 K1 knowledge-based update, 1 K2 insert, 2 K3 delete,
    3 K4 insert–delete, 4 K5 insert–delete–update, 5 K6 threshold, 6 R1
    random update, 7 R2 random insert, 8 R3 random delete, 9 R4 random
    insert–delete, 10 R5 random insert–delete–update, 11 R6 random threshold.
    :meth:`action_masks` tells which can act on the current solution; one
    that cannot leaves the solution unchanged and costs no evaluation.

    ## Observation Space

    ``Box(60,)`` float32, problem-independent search state (``OBS_NAMES``):

    =======  ====================  =====  ====  ==========================================
    index    name                  min    max   meaning
    =======  ====================  =====  ====  ==========================================
    0–5      current_n1..n6        0      1     normalized cost terms of the current path
    6–11     best_n1..n6           0      1     normalized cost terms of the best path
    12       current_rel           0      2     current total / initial total (clipped)
    13       best_rel              0      1     best total / initial total
    14       last_delta            -1     1     last step's (candidate - current) / initial
    15       accepted              0      1     last candidate accepted
    16       improved_best         0      1     last step improved the best
    17       stall                 0      1     log1p(steps since best improved) / log1p(1000)
    18       budget_used           0      1     evaluations / budget (no budget: steps / max_steps)
    19       n_points              0      1     control points / cap (n_samples)
    20       feasible              0      1     current path is feasible (f1 = .. = f4 = 0)
    21       current_violation     0      1     current V / (w1 + w2 + w3 + w4)
    22       best_violation        0      1     best V / (w1 + w2 + w3 + w4)
    23       best_feasible         0      1     best path is feasible
    24–35    last_K1..last_R6      0      1     one-hot of the last action
    36–47    success_K1..R6        0      1     per-heuristic EMA (0.1) of "improved current"
    48–59    gain_K1..R6           -1     1     per-heuristic EMA of -delta / initial, clipped
    =======  ====================  =====  ====  ==========================================

    ## Rewards

    Every reward tracks the *total* cost of SPEC §4, so under the default
    ``constraints="feasibility_first"`` reaching feasibility (total below
    ``J_max + 1``) is the largest improvement an episode can make.

    ``"best_improvement"`` (default): ``(best_before - best_after) /
    initial_total`` — non-negative, and an episode's return is the relative
    improvement of the best total cost, ``1 - best_final / initial``.
    ``"current_improvement"``: the same for the current solution (may be
    negative under AM).  ``"log_best"``: ``log(best_before / best_after)``,
    so the return is ``log(initial / best_final)``.  ``"new_best"``: the sparse
    reward of DR-ALNS (Reijnen et al. 2024), ``NEW_BEST_REWARD`` (5) for a step
    that improves the best total, else 0.

    ## Info

    ``cost``, ``best_cost`` (totals), ``violation``, ``objective`` and
    ``feasible`` of the current path, ``best_feasible``,
    ``evals_to_feasible`` (the evaluations spent when the best path first
    was feasible, lookahead included; ``None`` until then), ``evaluations``, ``raw`` and
    ``normalized`` terms, ``n_control_points``; a step adds ``action``,
    ``acted``, ``op``, ``accepted``, ``improved``, ``delta`` and
    ``step_evaluations``.

    ## Starting State

    A scenario (fixed, drawn from a set, or generated) and ``n_control_points``
    random control points at feasible heights, drawn from the env's
    generator; the first evaluation counts against the budget.

    ## Episode End

    Never terminated (there is no goal state).  Truncated when ``budget``
    cost evaluations have been spent, or by ``TimeLimit``
    (``max_episode_steps=1000`` for ``UAVPath-v0``, the paper's iterations).

    ## Arguments

    :param scenario: a :class:`Scenario`, a :class:`ScenarioSet`, a path to a
        scenario(-set) file, ``"random"`` (a new seeded random scenario each
        episode, :func:`uavpath_env.random_scenario` of either kind),
        ``"stream"`` (the wider instance stream of
        :func:`uavpath_env.model.generators.random_instance`: 96–160 nodes, 1–3
        spheres or cylinders, varied heights and clearance bands; an infinite,
        reproducible sequence: same seed, same scenarios), ``"real_stream"``
        (:func:`uavpath_env.model.real_stream.real_instance`: crops of the
        real-terrain validation half's elevation models, 1-300 m cells,
        relief from flat to ten times the clearance band, both missions,
        ``n_max: "auto"``; reproducible the same way), ``"mixed_stream"``
        (each reset one ``np_random.random()`` draw picks ``"stream"`` below
        ``1 - real_share`` (0.5 by default), else ``"real_stream"``; issue 24's
        training distribution) or ``None`` (the shipped default, benchmark A-smooth).
    :param acceptance: ``"AM"``, ``"OI"``, ``"IE"`` (default) or ``"SA"``
        (simulated annealing, not one of the paper's three; :data:`ACCEPTANCE_PLUS`).
        SA's rule, with ``p`` the budget fraction spent once the candidate is
        evaluated (``evaluations / budget``; without a budget ``steps /
        max_steps``, the step counted): while ``p <= SA_WARMUP`` (0.02), and
        after that while fewer than ``SA_MIN_WORSE`` (5) positive deltas are
        recorded and ``p <= SA_WARMUP_MAX`` (0.1), every candidate is accepted
        and each positive ``delta`` recorded; at the first worsening candidate
        after it, ``T0 = mean(positive deltas) / ln(1 /
        SA_ACCEPT0)`` (so that worsening is accepted with probability 0.5;
        ``T0 = 0`` if none was recorded); then ``T = sa_temperature(T0, p)``,
        geometric cooling to ``1e-3 * T0`` at ``p = 1``.  A candidate with
        ``delta <= 0`` is accepted without a draw; a worsening one (``delta >
        0``) after the warm-up takes exactly one ``np_random.random()``, drawn
        after the heuristic's own draws, and is accepted iff that draw is below
        ``exp(-delta / T)`` (``0`` when ``T == 0``).  Same seed, same episode.
    :param n_control_points: initial control points, or ``"auto"``: 5 on
        smooth terrain and 7 on rough (terrain ruggedness statistic >= 1:
        :func:`uavpath_env.model.rules.is_rough`), the paper's choice for its
        hyper-heuristic.
    :param budget: cost evaluations per episode (``None``: no limit but the
        ``TimeLimit``).
    :param max_steps: the episode length ``budget_used`` counts against when
        there is no budget (default 1000, ``UAVPath-v0``'s ``TimeLimit``; the
        env cannot see that wrapper, so pass the same number when you change it).
        It does not end episodes.
    :param reward: one of :data:`REWARDS`.
    :param scenario_selection: ``"random"`` (seeded) or ``"round_robin"`` over a set.
    :param render_mode: ``None``, ``"rgb_array"`` (an ``(H, W, 3)`` picture of the
        plan view) or ``"html"`` (a self-contained interactive 3-D page of the
        scenario with the current and the best path, as a string:
        :func:`uavpath_env.views.view3d.view_html`).  Gymnasium lets an env name its
        own render modes in ``metadata["render_modes"]``; ``"html"`` is one,
        in the spirit of ``"ansi"`` (the frame as text).
    :param feasible_moves: under ``constraints="feasibility_first"``, new
        points are placed in the feasible region (outside threats, passing the
        3 x 3 clearance test: :mod:`uavpath_env.search.heuristics`).  ``False`` keeps
        the paper's placement (an ablation switch).
    :param feasible_start: under ``"feasibility_first"``, the initial path's
        random points are sorted along the route and repaired the same way
        (:func:`uavpath_env.initial_path`); ``False`` keeps the paper's.
    :param search_margins: under ``"feasibility_first"``, the episode's costs
        are those of the search model (:func:`uavpath_env.model.cost.search_model`):
        the constraints with margins of the search's own, so that what the
        episode calls feasible keeps every constraint all along the curve
        (SPEC §4's flown check).  Totals, rewards, ``feasible`` and
        ``evals_to_feasible`` are the search model's; a path's cost on the
        scenario is ``CostModel(scenario).evaluate(points)``, which
        :func:`agents.run_agent` reports.  ``False``: the scenario's own
        cost (an ablation switch).
    :param sa_accept0: with ``acceptance="SA"``, the probability with which
        the warm-up's mean worsening is accepted at the start temperature
        (default :data:`~uavpath_env.search.acceptance.SA_ACCEPT0`, 0.5).
    :param sa_end_ratio: with ``acceptance="SA"``, the temperature at the
        budget's end over the start temperature (default
        :data:`~uavpath_env.search.acceptance.SA_END_RATIO`, 1e-3).
    :param real_share: with ``scenario="mixed_stream"``, the probability that a
        reset draws a real-terrain crop (``"real_stream"``) rather than a
        generated instance, in ``[0, 1]`` (default :data:`REAL_SHARE`, 0.5, the
        even mix); any other value with another ``scenario`` raises ``ValueError``.

    ## Version History

    * v0: initial version (observation of 57 entries).
    * v0, later: observation 18 counts steps / ``max_steps`` without a budget (it
      was always 0 under ``gym.make``).
    * v0, feasibility first: the scenario's ``constraints`` (default
      ``"feasibility_first"``) sets the total cost; the observation gains
      ``current_violation``, ``best_violation`` and ``best_feasible`` (60
      entries; the per-heuristic blocks move to 24–59); ``info`` gains
      ``violation``, ``objective`` and ``evals_to_feasible``.  Policies
      trained on the 57-entry observation do not load.
    * v0, flown feasibility: C1, C2 and C4 at the constraint samples of SPEC
      §4 (at most ``resolution`` apart along the curve); the episode's costs
      are the search model's (``search_margins``); the observation's terms 1,
      2 and 4 (which may now exceed 1) are clipped at 1.

    ## Example

    >>> import gymnasium as gym, uavpath_env
    >>> env = gym.make("UAVPath-v0", acceptance="IE")
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(0)
    """

    metadata = {"render_modes": ["rgb_array", "html"], "render_fps": 4}

    def __init__(
        self,
        scenario: Scenario | ScenarioSet | str | os.PathLike[str] | None = None,
        *,
        acceptance: str = "IE",
        n_control_points: int | str = "auto",
        budget: int | None = None,
        reward: str = "best_improvement",
        scenario_selection: str = "random",
        render_mode: str | None = None,
        max_steps: int = MAX_EPISODE_STEPS,
        feasible_moves: bool = True,
        feasible_start: bool = True,
        search_margins: bool = True,
        sa_accept0: float = SA_ACCEPT0,
        sa_end_ratio: float = SA_END_RATIO,
        real_share: float = REAL_SHARE,
    ) -> None:
        super().__init__()
        self._set: ScenarioSet | None = _scenario_set(scenario)
        self._random = self._set is None
        self._stream = self._random and scenario == "stream"
        self._real_stream = self._random and scenario == "real_stream"
        self._mixed_stream = self._random and scenario == "mixed_stream"
        self.real_share = check_number(real_share, "real_share", low=0.0, high=1.0)
        if self.real_share != REAL_SHARE and not self._mixed_stream:
            raise ValueError(
                f"real_share applies to scenario='mixed_stream' only, got real_share="
                f"{self.real_share!r} with scenario={scenario!r}"
            )
        if acceptance not in ACCEPTANCE_PLUS:
            raise ValueError(f"acceptance must be one of {ACCEPTANCE_PLUS}, got {acceptance!r}")
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
        if scenario_selection not in SELECTION:
            raise ValueError(
                f"scenario_selection must be one of {SELECTION}, got {scenario_selection!r}"
            )
        if budget is not None:
            budget = check_positive_int(
                budget,
                "budget",
                high=MAX_BUDGET,
                expected=f"a number of evaluations in [1, {MAX_BUDGET:,}]",
            )
        check_positive_int(max_steps, "max_steps", expected="a positive number of steps")
        if n_control_points != "auto":
            check_int(
                n_control_points, "n_control_points", low=2, expected="an integer >= 2 or 'auto'"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None, 'rgb_array' or 'html', got {render_mode!r}"
            )
        self.feasible_moves = check_bool(feasible_moves, "feasible_moves")
        self.feasible_start = check_bool(feasible_start, "feasible_start")
        self.search_margins = check_bool(search_margins, "search_margins")
        self.sa_accept0, self.sa_end_ratio = check_sa_settings(sa_accept0, sa_end_ratio)
        self.acceptance = acceptance
        self.reward_name = reward
        self.budget = budget
        self.max_steps = int(max_steps)
        self.n_control_points = n_control_points
        self.scenario_selection = scenario_selection
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(N_HEURISTICS)
        self.observation_space = spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)
        self._contexts: dict[int, HeuristicContext] = {}
        self._rr = 0
        self._obs = np.zeros(len(OBS_NAMES), dtype=np.float32)
        self.scenario: Scenario | None = None
        self._current: Solution | None = None

    # ----------------------------------------------------------- properties
    @property
    def scenarios(self) -> ScenarioSet | None:
        """The scenario set episodes are drawn from (``None`` for a stream)."""
        return self._set

    @property
    def current(self) -> Solution:
        """The current solution."""
        return self._current  # type: ignore[return-value]

    @property
    def current_cost(self) -> float:
        """Total cost of the current solution."""
        return self._current.cost.total  # type: ignore[union-attr]

    @property
    def best_cost(self) -> float:
        """Best total cost found this episode."""
        return self._best.cost.total

    @property
    def best_control_points(self) -> np.ndarray:
        """Control points of the best solution, ``(n, 3)`` metres."""
        return self._best.points

    @property
    def best(self) -> Solution:
        """The best solution this episode."""
        return self._best

    @property
    def context(self) -> HeuristicContext:
        """The heuristic context (scenario, cost model) of this episode."""
        return self._ctx

    # -------------------------------------------------------------- episode
    def _choose_scenario(self, options: dict[str, Any] | None) -> Scenario:
        sid = None if options is None else options.get("scenario_id")
        if self._random:
            if sid is not None:
                raise ValueError(f"scenario_id cannot be used with scenario={self._kind()!r}")
            if self._mixed_stream:
                if self.np_random.random() < 1.0 - self.real_share:
                    return random_instance(self.np_random)
                return real_instance(self.np_random)
            if self._stream:
                return random_instance(self.np_random)
            if self._real_stream:
                return real_instance(self.np_random)
            kind = "smooth" if self.np_random.random() < 0.5 else "rough"
            return random_scenario(self.np_random, kind=kind)
        assert self._set is not None
        if sid is not None:
            if is_int(sid):
                if not 0 <= sid < len(self._set):
                    raise ValueError(
                        f"unknown scenario_id {sid}; valid: 0..{len(self._set) - 1} "
                        f"or {self._set.names}"
                    )
                return self._set[int(sid)]
            return self._set.get(sid)
        if len(self._set) == 1:
            return self._set[0]
        if self.scenario_selection == "round_robin":
            s = self._set[self._rr % len(self._set)]
            self._rr += 1
            return s
        return self._set[int(self.np_random.integers(len(self._set)))]

    def _kind(self) -> str:
        if self._mixed_stream:
            return "mixed_stream"
        return "stream" if self._stream else ("real_stream" if self._real_stream else "random")

    def _context(self, s: Scenario) -> HeuristicContext:
        ctx = self._contexts.get(id(s))
        if ctx is None or ctx.scenario is not s:
            if len(self._contexts) > 64:
                self._contexts.clear()
            ctx = self._contexts[id(s)] = HeuristicContext(
                s, search_model(s, self.search_margins), feasible_moves=self.feasible_moves
            )
        return ctx

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: choose the scenario, draw the initial path and evaluate it.

        :param seed: reseeds the env's generator; a seeded reset also restarts
            the round robin over a scenario set, so one seed gives one episode.
        :param options: ``scenario_id`` (an index or name in the set; not with
            ``scenario="random"``) and ``control_points`` (an ``(n, 3)`` initial
            path instead of a random one).
        :returns: the observation and the info (with ``scenario``, the name).
        """
        check_seed(seed, "seed", allow_none=True)
        super().reset(seed=seed)
        if seed is not None:
            self._rr = 0  # a seeded reset restarts the round robin: same seed, same episode
        s = self._choose_scenario(options)
        self.scenario = s
        self._ctx = self._context(s)
        n = self.n_control_points
        if n == "auto":
            n = hyper_heuristic_control_points(s)
        if options is not None and options.get("control_points") is not None:
            pts = np.array(as_control_points(options["control_points"]))
        else:
            pts = self._initial_points(s, int(n))
        self.evaluations = 0
        self.steps = 0
        self._lookahead: dict[int, tuple[str, Solution | None]] = {}  # action -> (op, candidate)
        self._pending_evals = 0
        sol = self._evaluate(pts)
        self._current = sol
        self._best = sol
        self.initial_cost = sol.cost.total
        self._scale = max(self.initial_cost, 1e-12)
        self.trace: list[float] = [sol.cost.total]
        self.evals_to_feasible: int | None = 1 if sol.cost.feasible else None
        self._viol_scale = max(float(np.sum(s.weights[:4])), 1e-12)
        self._pending_evals = 0
        self._stall = 0
        self._sa_sum = 0.0  # SA warm-up: sum and count of the positive deltas
        self._sa_count = 0
        self._sa_t0: float | None = None  # SA start temperature, set after the warm-up
        self._succ = np.zeros(N_HEURISTICS)
        self._gain = np.zeros(N_HEURISTICS)
        self._gain_obs = np.zeros(N_HEURISTICS)  # the EMA clipped to [-1, 1]
        self._observe(-1, False, False, 0.0, False, False)
        return self._obs.copy(), self._info_reset()

    def _initial_points(self, s: Scenario, n: int) -> np.ndarray:
        """The episode's initial path ``(n, 3)`` (the paper's random one, §5.1.1)."""
        return initial_path(s, n, self.np_random, repair=None if self.feasible_start else False)

    def _accept_fixed(self, delta: float) -> bool:
        """Whether the env's ``acceptance`` keeps a candidate ``delta`` above the current.

        AM: always; OI: ``delta < 0``; IE: ``delta <= 0``; SA: :meth:`_sa_accept`.
        """
        acc = self.acceptance
        if acc == "SA":
            return self._sa_accept(delta)
        return True if acc == "AM" else (delta < 0.0 if acc == "OI" else delta <= 0.0)

    def _close_step(self, prev_best: float, prev_cur: float, step_evals: int) -> tuple[float, bool]:
        """End a step's bookkeeping: the trace, the stall count; the reward and a new best.

        The trace gets the best total after each of the step's ``step_evals``
        evaluations (a candidate becomes the best only when the step applies
        it, after the step's last evaluation).
        """
        if step_evals:
            if step_evals > 1:
                self.trace.extend([prev_best] * (step_evals - 1))
            self.trace.append(self._best.cost.total)
        best = self._best.cost.total
        improved_best = best < prev_best
        self._stall = 0 if improved_best else self._stall + 1
        return self._reward(prev_best, best, prev_cur), improved_best

    def _reward(self, prev_best: float, best: float, prev_cur: float) -> float:
        """The step's reward by ``reward`` (class docstring, *Rewards*)."""
        name = self.reward_name
        if name == "best_improvement":
            return (prev_best - best) / self._scale
        if name == "current_improvement":
            return (prev_cur - self._current.cost.total) / self._scale  # type: ignore[union-attr]
        if name == "log_best":
            return math.log(max(prev_best, 1e-12) / max(best, 1e-12))
        return NEW_BEST_REWARD if best < prev_best else 0.0

    def _evaluate(self, pts: np.ndarray) -> Solution:
        sol = self._ctx._solution(pts)
        self.evaluations += 1
        self._pending_evals += 1
        return sol

    def _move(self, a: int, cur: Solution) -> tuple[str, Any, Any, Any]:
        """Heuristic ``a`` on ``cur``, the current solution; evaluated and counted if it acts."""
        op, pts, res, seg = propose_evaluate(a, cur, self._ctx, self.np_random)
        if res is not None:
            self.evaluations += 1
            self._pending_evals += 1
        return op, pts, res, seg

    def _new_best(self, cand: Solution, at_eval: int) -> None:
        """Make ``cand`` the best; ``at_eval`` is the evaluation count spent by then."""
        self._best = cand
        if self.evals_to_feasible is None and cand.cost.feasible:
            self.evals_to_feasible = at_eval

    def _sa_accept(self, delta: float) -> bool:
        """Simulated-annealing acceptance of a candidate ``delta`` (see ``acceptance``)."""
        if delta <= 0.0:
            return True
        p = (
            self.evaluations / self.budget
            if self.budget is not None
            else self.steps / self.max_steps
        )
        warm = p <= SA_WARMUP or (self._sa_count < SA_MIN_WORSE and p <= SA_WARMUP_MAX)
        if warm and self._sa_t0 is None:
            self._sa_sum += delta
            self._sa_count += 1
            return True
        if self._sa_t0 is None:
            mean = self._sa_sum / self._sa_count if self._sa_count else 0.0
            self._sa_t0 = mean / math.log(1.0 / self.sa_accept0)
        t = sa_temperature(self._sa_t0, p, self.sa_end_ratio)
        u = float(self.np_random.random())  # one draw per worsening candidate
        return t > 0.0 and u < math.exp(-delta / t)

    def _budget_left(self) -> int | None:
        return None if self.budget is None else self.budget - self.evaluations

    # ------------------------------------------------------------ lookahead
    def lookahead(self, actions: Sequence[int] | None = None) -> np.ndarray:
        """Apply heuristics to the current solution and return the candidates' totals.

        :param actions: action indices (default: all twelve).
        :return: ``(len(actions),)`` float64 totals; ``inf`` where the
            heuristic cannot act or the budget is spent.  Each evaluated
            candidate costs one evaluation; a following :meth:`step` with a
            looked-ahead action applies that very candidate at no further cost.
        """
        cur = self._current
        if cur is None:
            raise RuntimeError("call reset() before lookahead()")
        acts = range(N_HEURISTICS) if actions is None else actions
        out = np.full(len(acts), np.inf)
        for i, a in enumerate(acts):
            a = self._check_action(a)
            if a in self._lookahead:
                sol = self._lookahead[a][1]
                out[i] = np.inf if sol is None else sol.cost.total
                continue
            left = self._budget_left()
            if left is not None and left <= 0:
                continue
            op, pts, res, pen = self._move(a, cur)
            sol = None
            if res is not None:
                sol = _solution(pts, res, pen)
                out[i] = sol.cost.total
            self._lookahead[a] = (op, sol)
        return out

    def action_masks(self) -> np.ndarray:
        """``(12,)`` bool: which heuristics can change the current solution."""
        if self._current is None:
            raise RuntimeError("call reset() before action_masks()")
        return self._ctx.mask(self._current.n).copy()

    def _check_action(self, action: Any) -> int:
        if type(action) in _INT_TYPES and 0 <= action < N_HEURISTICS:
            return int(action)  # the common case, checked first
        a = action
        if isinstance(a, np.ndarray) and a.size == 1 and a.dtype.kind in "iu":
            a = a.reshape(-1)[0]  # a 0-d or one-element integer array (a policy's output)
        if not is_int(a) or not 0 <= a < N_HEURISTICS:
            raise ValueError(f"action must be an integer in [0, 11], got {action!r}")
        return int(a)

    # ----------------------------------------------------------------- step
    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply heuristic ``action`` to the current path and accept or reject the candidate.

        A heuristic that cannot act (or a spent budget) leaves the path unchanged
        and costs no evaluation.  Returns Gymnasium's 5-tuple; ``terminated`` is
        always ``False`` and ``truncated`` says the budget is spent.
        """
        if self._current is None:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        cur = self._current
        prev_best = self._best.cost.total
        prev_cur = cur.cost.total
        cand: Solution | None = None
        cached = self._lookahead.get(a) if self._lookahead else None
        if cached is not None:
            op, cand = cached
            self._lookahead = {}
        else:
            if self._lookahead:
                self._lookahead = {}
            left = self._budget_left()
            if left is not None and left <= 0:
                op = "none"
            else:
                op, pts, res, pen = self._move(a, cur)
        acted = op != "none"
        step_evals = self._pending_evals
        self._pending_evals = 0
        self.steps += 1
        if not acted:
            delta = 0.0
            accepted = False
            improved = False
        else:
            ct = cand.cost.total if cand is not None else float(res[12])
            delta = ct - prev_cur
            improved = delta < 0.0
            accepted = self._accept_fixed(delta)
            if accepted:
                if cand is None:
                    cand = _solution(pts, res, pen)
                self._current = cand
                if ct < prev_best:
                    self._new_best(cand, self.evaluations)
        reward, improved_best = self._close_step(prev_best, prev_cur, step_evals)
        best = self._best.cost.total
        self._observe(a, acted, improved, delta, accepted, improved_best)
        left = self._budget_left()
        truncated = left is not None and left <= 0
        c = self._current.cost
        info = StepInfo(
            {
                "action": a,
                "acted": acted,
                "op": op,
                "accepted": accepted,
                "improved": improved,
                "delta": delta,
                "cost": c.total,
                "best_cost": best,
                "violation": c.violation,
                "objective": c.objective,
                "feasible": c.feasible,
                "best_feasible": self._best.cost.feasible,
                "evals_to_feasible": self.evals_to_feasible,
                "evaluations": self.evaluations,
                "step_evaluations": step_evals,
                "raw": c.raw.copy(),
                "normalized": c.normalized.copy(),
                "n_control_points": self._current.n,
            }
        )  # one literal: this is the hot path (same keys as _info() plus the step's)
        return self._obs.copy(), float(reward), False, truncated, info

    def _observe(
        self, a: int, acted: bool, improved: bool, delta: float, accepted: bool, improved_best: bool
    ) -> None:
        """Update the per-heuristic EMAs (when ``a`` acted) and write the observation."""
        cur, best = self._current.cost, self._best.cost  # type: ignore[union-attr]
        # Without a budget, steps / max_steps (the unwrapped env cannot see a TimeLimit:
        # gymnasium gives it no max_episode_steps).
        used = (
            self.evaluations / self.budget
            if self.budget is not None
            else self.steps / self.max_steps
        )
        write_observation(
            self._obs,
            cur.normalized,
            best.normalized,
            cur.total,
            best.total,
            cur.feasible,
            self._scale,
            delta,
            accepted,
            improved_best,
            self._stall,
            used,
            self._current.n / self._ctx.n_cap,  # type: ignore[union-attr]
            a,
            acted,
            improved,
            _EMA,
            self._succ,
            self._gain,
            self._gain_obs,
            cur.violation,
            best.violation,
            best.feasible,
            self._viol_scale,
        )

    def _info(self) -> StepInfo:
        c = self._current.cost  # type: ignore[union-attr]
        b = self._best.cost
        return StepInfo(
            {
                "cost": c.total,
                "best_cost": b.total,
                "violation": c.violation,
                "objective": c.objective,
                "feasible": c.feasible,
                "best_feasible": b.feasible,
                "evals_to_feasible": self.evals_to_feasible,
                "evaluations": self.evaluations,
                "raw": c.raw.copy(),
                "normalized": c.normalized.copy(),
                "n_control_points": self._current.n,  # type: ignore[union-attr]
            }
        )

    def _info_reset(self) -> dict[str, Any]:
        info = self._info()
        info["scenario"] = self.scenario.name  # type: ignore[union-attr]
        return info

    # --------------------------------------------------------------- render
    def render(self) -> np.ndarray | str | None:
        """The current path, drawn as ``render_mode`` asks.

        An ``(H, W, 3)`` uint8 picture for ``render_mode="rgb_array"``, or an
        interactive 3-D HTML page (a string) with the best path too for ``"html"``;
        ``None`` (with a warning) without a render mode.
        """
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode ('rgb_array' or 'html')")
            return None
        s = self.scenario
        if self._current is None or s is None:
            raise RuntimeError("call reset() before render()")
        if self.render_mode == "html":
            return view_html(
                s,
                {"current": self._current.points, "best": self._best.points},
                title=f"{s.name}: step {self.steps}",
            )
        from uavpath_env.views.render import render_rgb

        return render_rgb(s, self._current.points)
