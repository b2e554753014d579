"""``UAVPathWide-v0``: the improvement loop with a wider action (issue 12).

``UAVPath-v0`` (:class:`uavpath_env.envs.env.UAVPathEnv`) keeps the paper's design:
one of twelve heuristics a step under a fixed acceptance.  Here the agent also
picks *how* a move is accepted and *how hard* it searches, the levers that
made learned hyper-heuristics beat strong baselines (DR-ALNS, Reijnen et al.
2024; DRLH, Kallestad et al. 2023; Sobotka et al. 2025):

``MultiDiscrete([13, 4, 4])`` — (move, acceptance level, intensity):

- *move* 0–11: the heuristics K1–R6 (as ``UAVPath-v0``); 12 ``refine``: a
  continuous refinement of all interior control points, generations of a
  CMA-ES (the ``cma`` package) on the path's :class:`~uavpath_env.search.pathbox.PathBox`
  encoding (``REFINE_POPSIZE`` candidates a generation, bounded to the box).
  The strategy's state (mean, step size, covariance) carries over from one
  refine step to the next as long as the current path is the one it last
  left (its accepted best candidate or its unchanged start); after another
  move changed the path, the next refine restarts from the new current path
  with step size ``min(sigma, REFINE_SIGMA0)`` (the old ``sigma`` when the
  number of control points is unchanged, else ``REFINE_SIGMA0``).
- *acceptance level* 0–3 (:data:`ACCEPT_LEVELS`): ``IE`` (accept when not
  worse), ``SA-low`` / ``SA-high`` (accept a worse candidate with
  probability ``exp(-delta / T)``, ``T = tau * |current total|``, ``tau`` =
  :data:`SA_TAU`, 0.002 or 0.02: one ``np_random.random()`` per worsening
  candidate, drawn after the move's own draws), ``AM`` (accept all).
- *intensity* 0–3 (:data:`INTENSITIES`, ``k`` = 1, 2, 4, 12): a heuristic is
  applied ``k`` times to the current path and the best of the ``k``
  candidates is the step's candidate (comma selection, as GR does over the
  twelve heuristics); ``refine`` runs ``k`` generations.  Every candidate is
  a counted evaluation; no step passes the budget (a step is cut where the
  budget ends).

Each lever can be switched off (an ablation, or a narrower design):
``acceptance_control=False`` makes the second component ``Discrete(1)`` and
uses the env's ``acceptance`` (AM, OI, IE or SA, as ``UAVPath-v0``);
``intensity_control=False`` makes the third ``Discrete(1)`` (``k = 1``);
``refine=False`` leaves 12 moves.  ``refine_sigma0`` (default
:data:`REFINE_SIGMA0`, a fraction of the box) and ``refine_popsize``
(default :data:`REFINE_POPSIZE`) set the refinement's start step size and
population; the observation's step-size entry stays ``sigma /
REFINE_SIGMA0`` (clipped to 1), so a trained policy reads the same scale.

Issue 24 adds options that make the moves compose with refinement, each
off by default (so ``REFINE`` and the issue-12/20 policies keep their
behaviour, bit for bit):

- ``refine_carry="recentre"`` (default ``"restart"``): after another move
  was accepted, the next refine carries the strategy over instead of
  restarting it: the mean moves to the new path, step size and covariance
  stay; across a change of the number of control points a new strategy
  starts with the old step size and per-coordinate spreads of the old
  covariance mapped to the new points
  (:mod:`uavpath_env.search.refine_state`).
- ``aimed_refine=True``: move 13, ``refine-aimed``: CMA-ES generations on
  the costliest interior point and its interior neighbours only (the
  violation shares while infeasible, the line-of-sight shares once
  feasible); the other points stay the current path's, bit for bit.  Its
  strategy carries on while the path and the window stay.
- ``greedy_move=True``: the last move, ``greedy``: the ``GR`` selector's
  step as one move, one candidate of every heuristic that can act and the
  best of them (``k`` rounds with the intensity).
- ``sigma_control=True``: a fourth action component, a step-size factor of
  :data:`SIGMA_FACTORS` (0.5, 1, 2) applied to the strategy before a refine
  or aimed step (dynamic algorithm configuration of CMA-ES's step size, as
  DACBench's CMA-ES benchmark).
- ``restart_move=True``: the last move, ``refine-restart``: an IPOP restart
  of the refinement (Auger & Hansen 2005): a new CMA-ES from the current
  path at the start step size ``refine_sigma0`` with twice the population
  of the episode's last strategy (at most :data:`MAX_POPSIZE`), then ``k``
  generations; later refine steps go on with it.  With this option a
  strategy that stops (``es.stop()``) restarts the same way, instead of
  at its own last step size with the same population.
- ``heuristic_moves=False``: the move component offers only the refine
  family (refine, and ``refine-aimed`` / ``refine-restart`` where their
  options are on, in that order): a refine-only dynamic algorithm
  configuration, where the policy sets the refinement's acceptance,
  generations a step and (with ``sigma_control``) step size, and (with
  ``restart_move``) when it restarts.  The move index the agent passes is
  a position in that list (as is ``info["action"]``'s, the action as
  passed); ``info["op"]`` names the move.
- ``scale_free_obs=True``: the observation ends with
  :data:`~uavpath_env.envs.scale_free.SCALE_FREE_NAMES` (12 entries in
  ``[0, 1]`` that mean the same at every scale).

The options' own observation entries (``last_aimed``, ``last_greedy``,
``last_restart`` and ``refine_pop_level``: the IPOP doublings so far over 8,
clipped to 1; the step-size factor one-hot) come after :data:`EXTRA_OBS_NAMES`, before the
scale-free ones; :attr:`UAVPathWideEnv.obs_names` lists them all.

Observation: ``UAVPath-v0``'s 60 entries (a refine step leaves the heuristic
one-hot at zero) and, with ``extra_obs=True`` (default), the
:data:`EXTRA_OBS_NAMES` (13 more, all in ``[0, 1]`` but the gain's ``[-1,
1]``): the last move was refine; refine's success and gain EMAs (as the
heuristics' ones); one-hots of the last acceptance level and intensity;
the refinement's step size ``sigma / REFINE_SIGMA0`` (0 without one) and
whether it is in step with the current path.

``start``: ``"random"`` (the paper's initial path, as ``UAVPath-v0``) or
``"line"`` (the straight line between the endpoints at mid clearance band,
:meth:`PathBox.start`, the start of the ``CMA-ES`` agent), with the same
number of control points.

Every other argument, the rewards, the info and the episode end are
``UAVPath-v0``'s; :meth:`lookahead` is not offered (intensity replaces it).
Same seed, same episode: the refinement draws its normal deviates from its
own generator, seeded by one ``np_random.integers`` draw when it (re)starts,
never from ``numpy.random``'s global state.

Example
-------
>>> import gymnasium as gym, uavpath_env
>>> env = gym.make("UAVPathWide-v0", budget=1000)
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step([12, 0, 1])  # refine, IE, 2 generations
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from uavpath_env.envs.env import UAVPathEnv, _solution
from uavpath_env.envs.observation import OBS_HIGH, OBS_LOW, OBS_NAMES, OBS_SIZE
from uavpath_env.envs.scale_free import SCALE_FREE_NAMES, scale_free_features
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import check_bool, check_choice, check_int, check_number, is_int
from uavpath_env.search.heuristics import N_HEURISTICS, Solution
from uavpath_env.search.pathbox import PathBox
from uavpath_env.search.refine_state import (
    CARRY_MODES,
    aim_window,
    interior_weights,
    mapped_stds,
    recentre,
    window_coordinates,
)

__all__ = [
    "ACCEPT_LEVELS",
    "AIMED",
    "CARRY_MODES",
    "ENV_IDS",
    "EXTRA_OBS_NAMES",
    "INTENSITIES",
    "MAX_POPSIZE",
    "REFINE",
    "REFINE_POPSIZE",
    "REFINE_SIGMA0",
    "check_refine_settings",
    "SA_TAU",
    "SIGMA_FACTORS",
    "STARTS",
    "UAVPathWideEnv",
    "WIDE_OBS_NAMES",
    "make_env",
]

#: The env ids :func:`make_env` builds: the paper's design and the widened action set.
ENV_IDS = ("UAVPath-v0", "UAVPathWide-v0")
#: Move index of the continuous refinement.
REFINE = N_HEURISTICS
#: Move index of the aimed refinement (with ``aimed_refine=True``).
AIMED = N_HEURISTICS + 1
#: Step-size factors of the ``sigma_control`` component (applied before a refine step).
SIGMA_FACTORS = (0.5, 1.0, 2.0)
#: The acceptance levels of the second action component.
ACCEPT_LEVELS = ("IE", "SA-low", "SA-high", "AM")
#: Relative SA temperatures of the levels (``T = tau * |current total|``; IE 0, AM inf).
SA_TAU = (0.0, 0.002, 0.02, math.inf)
#: Candidates per step (heuristics) or generations (refine) of the third component.
INTENSITIES = (1, 2, 4, 12)
#: The refinement's CMA-ES: initial step size (fraction of the box) and population,
#: the ``CMA-ES`` agent's tuned settings (:mod:`agents.blackbox`).
REFINE_SIGMA0 = 0.075
REFINE_POPSIZE = 8
#: Largest population of the refinement (``refine_popsize``'s bound; IPOP restarts stop doubling).
MAX_POPSIZE = 1000
#: Initial paths of ``start``.
STARTS = ("random", "line")
#: The observation entries ``extra_obs`` adds after ``UAVPath-v0``'s 60.
EXTRA_OBS_NAMES: tuple[str, ...] = (
    "last_refine",
    "success_refine",
    "gain_refine",
    *(f"last_accept_{a}" for a in ACCEPT_LEVELS),
    *(f"last_k{k}" for k in INTENSITIES),
    "refine_sigma",
    "refine_in_step",
)
#: All observation names with ``extra_obs=True``.
WIDE_OBS_NAMES: tuple[str, ...] = (*OBS_NAMES, *EXTRA_OBS_NAMES)
_N_EXTRA = len(EXTRA_OBS_NAMES)
#: ``refine_pop_level`` is the IPOP doublings so far over this (clipped to 1).
_POP_DOUBLINGS = 8.0
_EMA = 0.1


def check_refine_settings(sigma0: float, popsize: int, prefix: str = "") -> tuple[float, int]:
    """``(refine_sigma0, refine_popsize)`` checked: ``(0, 1]`` and ``[2, 1000]``; ValueError.

    ``prefix`` goes before the field names in the message (``"wide."`` for a run's config).
    """
    return (
        check_number(sigma0, f"{prefix}refine_sigma0", low=1e-6, high=1.0),
        check_int(popsize, f"{prefix}refine_popsize", low=2, high=MAX_POPSIZE),
    )


class UAVPathWideEnv(UAVPathEnv):
    """``UAVPath-v0`` with a ``MultiDiscrete`` (move, acceptance, intensity) action.

    See the module docstring for the action, observation and options.

    :param scenario: as :class:`UAVPathEnv` (``"stream"``: the instance stream).
    :param refine: offer move 12, the CMA-ES refinement.
    :param acceptance_control: the agent picks the acceptance level; ``False``:
        the env's ``acceptance`` for every step.
    :param intensity_control: the agent picks ``k``; ``False``: ``k = 1``.
    :param extra_obs: append :data:`EXTRA_OBS_NAMES` to the observation.
    :param start: ``"random"`` or ``"line"`` (:data:`STARTS`).
    :param heuristic_moves: offer the twelve heuristics (and ``greedy``);
        ``False``: the move component is the refine family only (module docstring).
    :param kwargs: every other :class:`UAVPathEnv` argument.
    """

    def __init__(
        self,
        scenario: Any = None,
        *,
        refine: bool = True,
        acceptance_control: bool = True,
        intensity_control: bool = True,
        extra_obs: bool = True,
        start: str = "random",
        refine_sigma0: float = REFINE_SIGMA0,
        refine_popsize: int = REFINE_POPSIZE,
        refine_carry: str = "restart",
        aimed_refine: bool = False,
        sigma_control: bool = False,
        scale_free_obs: bool = False,
        greedy_move: bool = False,
        restart_move: bool = False,
        heuristic_moves: bool = True,
        **kwargs: Any,
    ) -> None:
        super().__init__(scenario, **kwargs)
        self.refine_sigma0, self.refine_popsize = check_refine_settings(
            refine_sigma0, refine_popsize
        )
        self.refine = check_bool(refine, "refine")
        self.acceptance_control = check_bool(acceptance_control, "acceptance_control")
        self.intensity_control = check_bool(intensity_control, "intensity_control")
        self.extra_obs = check_bool(extra_obs, "extra_obs")
        self.start = check_choice(start, "start", STARTS)
        self.refine_carry = check_choice(refine_carry, "refine_carry", CARRY_MODES)
        self.aimed_refine = check_bool(aimed_refine, "aimed_refine")
        self.sigma_control = check_bool(sigma_control, "sigma_control")
        self.scale_free_obs = check_bool(scale_free_obs, "scale_free_obs")
        self.greedy_move = check_bool(greedy_move, "greedy_move")
        self.restart_move = check_bool(restart_move, "restart_move")
        self.heuristic_moves = check_bool(heuristic_moves, "heuristic_moves")
        if not self.heuristic_moves and (not self.refine or self.greedy_move):
            raise ValueError(
                "heuristic_moves=False needs refine=True and greedy_move=False "
                "(the move component is the refine family only)"
            )
        if (
            self.aimed_refine or self.sigma_control or self.greedy_move or self.restart_move
        ) and not self.refine:
            raise ValueError(
                "aimed_refine, sigma_control, greedy_move and restart_move need refine=True"
            )
        #: Index of the greedy move (the last move; -1 without ``greedy_move``).
        self.greedy_index = (
            N_HEURISTICS + 1 + (1 if self.aimed_refine else 0) if self.greedy_move else -1
        )
        n_moves = (
            N_HEURISTICS
            + (1 if self.refine else 0)
            + (1 if self.aimed_refine else 0)
            + (1 if self.greedy_move else 0)
        )
        #: Index of the IPOP restart move (the last move; -1 without ``restart_move``).
        self.restart_index = n_moves if self.restart_move else -1
        #: The env's move index of each value of the move component (all moves, or
        #: the refine family with ``heuristic_moves=False``).
        self.moves: tuple[int, ...] = (
            tuple(range(n_moves + (1 if self.restart_move else 0)))
            if self.heuristic_moves
            else (
                REFINE,
                *((AIMED,) if self.aimed_refine else ()),
                *((self.restart_index,) if self.restart_move else ()),
            )
        )
        nvec = [
            len(self.moves),
            len(ACCEPT_LEVELS) if self.acceptance_control else 1,
            len(INTENSITIES) if self.intensity_control else 1,
        ]
        if self.sigma_control:
            nvec.append(len(SIGMA_FACTORS))
        self.nvec = np.array(nvec, dtype=np.int64)
        self.action_space = spaces.MultiDiscrete(self.nvec)
        names: list[str] = list(OBS_NAMES)
        lo_l, hi_l = [OBS_LOW], [OBS_HIGH]
        if self.extra_obs:
            names += EXTRA_OBS_NAMES
            lo_x = np.zeros(_N_EXTRA, np.float32)
            lo_x[2] = -1.0  # gain_refine
            lo_l.append(lo_x)
            hi_l.append(np.ones(_N_EXTRA, np.float32))
        more = [
            *(["last_aimed"] if self.aimed_refine else []),
            *(["last_greedy"] if self.greedy_move else []),
            *(["last_restart", "refine_pop_level"] if self.restart_move else []),
            *([f"last_sigma_x{f:g}" for f in SIGMA_FACTORS] if self.sigma_control else []),
            *(SCALE_FREE_NAMES if self.scale_free_obs else ()),
        ]
        names += more
        lo_l.append(np.zeros(len(more), np.float32))
        hi_l.append(np.ones(len(more), np.float32))
        #: The observation's entry names, in order (``WIDE_OBS_NAMES`` plus the options' own).
        self.obs_names: tuple[str, ...] = tuple(names)
        lo, hi = np.concatenate(lo_l), np.concatenate(hi_l)
        self.observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self._obs = np.zeros(OBS_SIZE + _N_EXTRA, dtype=np.float32)
        self._es: Any = None
        self._pop = self.refine_popsize

    # -------------------------------------------------------------- episode
    def _initial_points(self, s: Scenario, n: int) -> np.ndarray:
        if self.start == "line":
            return PathBox(s, n).start("terrain")
        return super()._initial_points(s, n)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """As :meth:`UAVPathEnv.reset`; also forgets the refinement's state."""
        self._es = None
        self._pop = self.refine_popsize
        self._es_anchor: Solution | None = None
        self._es_box: PathBox | None = None
        self._es_rng: np.random.Generator | None = None
        self._aim_es: Any = None
        self._aim_anchor: Solution | None = None
        self._aim_window: tuple[int, ...] = ()
        self._aim_rng: np.random.Generator | None = None
        self._r_succ = 0.0
        self._r_gain = 0.0
        self._last = (-1, -1, -1)
        self._last_sigma = -1
        obs, info = super().reset(seed=seed, options=options)
        return self._wide_obs(obs), info

    def lookahead(self, actions: Any = None) -> np.ndarray:
        """Not offered: the intensity component (best of ``k``) takes its place."""
        raise RuntimeError("UAVPathWide-v0 has no lookahead(); use the intensity (best of k)")

    def action_masks(self) -> np.ndarray:
        """``(sum(nvec),)`` bool, one block per component (MaskablePPO's layout).

        The move block is :meth:`UAVPathEnv.action_masks` plus refine (possible
        with an interior point); every acceptance level and intensity is possible.
        With ``heuristic_moves=False`` the move block has the refine family's
        entries only (:attr:`moves`).
        """
        moves = super().action_masks()
        if self.refine:
            moves = np.append(moves, self.current.n > 2)
        if self.aimed_refine:
            moves = np.append(moves, self.current.n > 2)
        if self.greedy_move:
            moves = np.append(moves, bool(moves[:N_HEURISTICS].any()))
        if self.restart_move:
            moves = np.append(moves, self.current.n > 2)
        moves = moves[list(self.moves)]
        return np.concatenate([moves, np.ones(int(self.nvec[1:].sum()), dtype=bool)])

    def _check_wide(self, action: Any) -> tuple[int, int, int, int]:
        a = np.asarray(action)
        size = int(self.nvec.shape[0])
        if a.shape == (1, size):
            a = a.reshape(size)
        ok = a.shape == (size,) and (
            a.dtype.kind in "iu" or (a.dtype.kind == "O" and all(is_int(v) for v in a))
        )
        if not ok or not all(0 <= int(v) < int(m) for v, m in zip(a, self.nvec, strict=True)):
            what = "move, acceptance, intensity" + (", step-size factor" if size == 4 else "")
            raise ValueError(
                f"action must be {size} integers ({what}) below {self.nvec.tolist()}, "
                f"got {action!r}"
            )
        sig = int(a[3]) if size == 4 else SIGMA_FACTORS.index(1.0)
        return int(a[0]), int(a[1]), int(a[2]), sig

    # ----------------------------------------------------------------- step
    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply (move, acceptance level, intensity); Gymnasium's 5-tuple."""
        if self._current is None:
            raise RuntimeError("call reset() before step()")
        pos, level, ik, sig = self._check_wide(action)
        move = self.moves[pos]  # the env's move index (``pos`` itself unless heuristic_moves=False)
        k = INTENSITIES[ik] if self.intensity_control else 1
        cur = self._current
        prev_best = self._best.cost.total
        prev_cur = cur.cost.total
        restart = move == self.restart_index
        refining = move == REFINE or restart or (self.aimed_refine and move == AIMED)
        if move == REFINE or restart:
            op, cand = self._refine(k, SIGMA_FACTORS[sig], restart=restart)
        elif move == self.greedy_index:
            op, cand = self._greedy(cur, k)
        elif move == AIMED:
            op, cand = self._aimed(k, SIGMA_FACTORS[sig])
        else:
            op, cand = self._best_of(move, cur, k)
        step_evals = self._pending_evals
        self._pending_evals = 0
        self.steps += 1
        acted = cand is not None
        delta, accepted, improved = 0.0, False, False
        if cand is not None:
            ct = cand.cost.total
            delta = ct - prev_cur
            improved = delta < 0.0
            accepted = self._accept(delta, level, prev_cur)
            if accepted:
                self._current = cand
                if move == REFINE or restart:
                    self._es_anchor = cand  # the strategy goes on from its own candidate
                elif self.aimed_refine and move == AIMED:
                    self._aim_anchor = cand
                if ct < prev_best:
                    self._new_best(cand, self.evaluations)
        reward, improved_best = self._close_step(prev_best, prev_cur, step_evals)
        if refining and acted:
            self._r_succ += _EMA * ((1.0 if improved else 0.0) - self._r_succ)
            self._r_gain += _EMA * (-delta / self._scale - self._r_gain)
        self._last = (move, level, ik)
        self._last_sigma = sig if refining else -1
        self._observe(
            move if move < N_HEURISTICS else -1,
            acted and move < N_HEURISTICS,
            improved,
            delta,
            accepted,
            improved_best,
        )
        left = self._budget_left()
        info = self._info()
        info.update(
            action=(pos, level, ik, sig) if self.sigma_control else (pos, level, ik),
            acted=acted,
            op=op,
            accepted=accepted,
            improved=improved,
            delta=delta,
            step_evaluations=step_evals,
            intensity=k,
            acceptance_level=ACCEPT_LEVELS[level] if self.acceptance_control else self.acceptance,
        )
        truncated = left is not None and left <= 0
        return self._wide_obs(self._obs), float(reward), False, truncated, info

    def _accept(self, delta: float, level: int, prev_cur: float) -> bool:
        if not self.acceptance_control:
            return self._accept_fixed(delta)
        if delta <= 0.0:
            return True
        tau = SA_TAU[level]
        if tau == 0.0:
            return False
        if math.isinf(tau):
            return True
        t = tau * max(abs(prev_cur), 1e-12)
        u = float(self.np_random.random())  # one draw per worsening candidate
        return u < math.exp(-delta / t)

    def _greedy(self, cur: Solution, k: int) -> tuple[str, Solution | None]:
        """GR's step as one move: the best of one candidate of every heuristic that can act.

        ``k`` rounds (the intensity) give the best of ``k`` candidates each;
        every candidate is a counted evaluation, in heuristic order.
        """
        best: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        op = "none"
        can = UAVPathEnv.action_masks(self)
        for _ in range(k):
            for a in range(N_HEURISTICS):
                if not can[a]:
                    continue
                left = self._budget_left()
                if left is not None and left <= 0:
                    break
                o, pts, res, pen = self._move(a, cur)
                if res is not None and (best is None or res[12] < best[1][12]):
                    best, op = (pts, res, pen), o
        return op, (None if best is None else _solution(*best))

    def _best_of(self, move: int, cur: Solution, k: int) -> tuple[str, Solution | None]:
        """The best of ``k`` applications of heuristic ``move`` to ``cur`` (``None``: none)."""
        best: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        op = "none"
        for _ in range(k):
            left = self._budget_left()
            if left is not None and left <= 0:
                break
            o, pts, res, pen = self._move(move, cur)
            if res is None:
                break  # the heuristic cannot act on this path
            if best is None or res[12] < best[1][12]:
                best, op = (pts, res, pen), o
        return op, (None if best is None else _solution(*best))

    def _new_cma(
        self,
        x0: np.ndarray,
        sigma: float,
        rng: np.random.Generator,
        stds: Any = None,
        popsize: int | None = None,
    ) -> Any:
        """A ``cma.CMAEvolutionStrategy`` drawing its deviates from ``rng`` (not numpy's global).

        ``popsize``: default the refinement's current one (``refine_popsize``, or
        what the IPOP restarts doubled it to).
        """
        import cma

        def randn(*shape: int) -> np.ndarray:
            return rng.standard_normal(shape)

        opts: dict[str, Any] = {
            "bounds": [0.0, 1.0],
            "popsize": self._pop if popsize is None else popsize,
            "seed": float("nan"),  # no numpy.random seeding: deviates come from randn
            "randn": randn,
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        if stds is not None:
            opts["CMA_stds"] = list(stds)
        return cma.CMAEvolutionStrategy(x0, sigma, opts)

    def _start_es(self, cur: Solution, ipop: bool = False) -> bool:
        """A new strategy from ``cur``; ``ipop``: at ``refine_sigma0`` with twice the population.

        ``False`` (nothing changed) when ``cur`` has no interior point.
        """
        box = PathBox(self.scenario, cur.n)  # type: ignore[arg-type]
        if box.dim == 0:
            return False
        sigma = self.refine_sigma0
        if ipop:
            self._pop = min(2 * self._pop, MAX_POPSIZE)
        elif self._es is not None and self._es_box is not None and self._es_box.n == cur.n:
            sigma = min(float(self._es.sigma), self.refine_sigma0)
        self._es_rng = np.random.default_rng(int(self.np_random.integers(2**63 - 1)))
        self._es = self._new_cma(box.encode(cur.points), sigma, self._es_rng)
        self._es_box = box
        self._es_anchor = cur
        return True

    def _carry_es(self, cur: Solution) -> bool:
        """``refine_carry="recentre"``: carry the strategy over to ``cur`` (module docstring)."""
        es, box, anchor = self._es, self._es_box, self._es_anchor
        assert es is not None and box is not None and anchor is not None
        if cur.n == box.n:
            recentre(es, box.encode(cur.points))
            self._es_anchor = cur
            return True
        new_box = PathBox(self.scenario, cur.n)  # type: ignore[arg-type]
        if new_box.dim == 0:
            return False
        w = interior_weights(anchor.points, cur.points)
        stds = mapped_stds(np.asarray(es.sm.covariance_matrix), w)
        sigma = min(float(es.sigma), self.refine_sigma0)
        assert self._es_rng is not None
        self._es = self._new_cma(new_box.encode(cur.points), sigma, self._es_rng, stds)
        self._es_box = new_box
        self._es_anchor = cur
        return True

    def _refine(
        self, k: int, factor: float = 1.0, restart: bool = False
    ) -> tuple[str, Solution | None]:
        """``k`` CMA-ES generations from the current path; the best candidate or ``None``.

        ``restart`` (the ``refine-restart`` move): an IPOP restart first.
        """
        cur = self._current
        assert cur is not None
        if restart:
            ready = self._start_es(cur, ipop=True)
        elif self._es is None or self._es.stop():
            ipop = self.restart_move and self._es is not None
            ready = self._start_es(cur, ipop=ipop)
        elif self._es_anchor is not cur:
            ready = self._carry_es(cur) if self.refine_carry == "recentre" else self._start_es(cur)
        else:
            ready = True
        if not ready:
            return "none", None
        es, box = self._es, self._es_box
        assert box is not None
        if factor != 1.0:
            es.sigma = float(np.clip(es.sigma * factor, 1e-8, 0.5))
        best = self._generations(es, k, box.decode)
        name = "refine-restart" if restart else "refine"
        return (name if best is not None else "none"), best

    def _aimed(self, k: int, factor: float = 1.0) -> tuple[str, Solution | None]:
        """``k`` generations of a CMA-ES on the costliest interior point and its neighbours."""
        cur = self._current
        assert cur is not None
        if cur.n <= 2:
            return "none", None
        box = PathBox(self.scenario, cur.n)  # type: ignore[arg-type]
        if self._aim_es is None or self._aim_anchor is not cur or self._aim_es.stop():
            window = aim_window(cur, self.np_random)
            keep = (
                self._aim_es is not None
                and self._aim_anchor is cur
                and window == self._aim_window
                and not self._aim_es.stop()
            )
            if not keep:
                idx = window_coordinates(window)
                self._aim_rng = np.random.default_rng(int(self.np_random.integers(2**63 - 1)))
                x = box.encode(cur.points)
                self._aim_es = self._new_cma(
                    x[idx], self.refine_sigma0, self._aim_rng, popsize=self.refine_popsize
                )
                self._aim_window = window
                self._aim_anchor = cur
                self._aim_full = x
        es = self._aim_es
        idx = window_coordinates(self._aim_window)
        full = self._aim_full

        rows = list(self._aim_window)
        anchor = np.asarray(cur.points)

        def decode(xs: np.ndarray) -> np.ndarray:
            # the points outside the window stay the current path's, bit for bit
            u = np.repeat(full[None, :], xs.shape[0], axis=0)
            u[:, idx] = xs
            out = np.repeat(anchor[None, :, :], xs.shape[0], axis=0)
            out[:, rows] = box.decode(u)[:, rows]
            return out

        if factor != 1.0:
            es.sigma = float(np.clip(es.sigma * factor, 1e-8, 0.5))
        best = self._generations(es, k, decode)
        return ("refine-aimed" if best is not None else "none"), best

    def _generations(self, es: Any, k: int, decode: Any) -> Solution | None:
        """Up to ``k`` ask/evaluate/tell rounds of ``es`` within the budget; the best candidate."""
        best: Solution | None = None
        for _ in range(k):
            left = self._budget_left()
            if left is not None and left <= 0:
                break
            xs = es.ask()
            m = len(xs) if left is None else min(len(xs), left)
            paths = decode(np.asarray(xs[:m]))
            sols = [self._evaluate(np.ascontiguousarray(p)) for p in paths]
            for sol in sols:
                if best is None or sol.cost.total < best.cost.total:
                    best = sol
            if m < len(xs):
                break
            es.tell(xs, [sol.cost.total for sol in sols])
            if es.stop():
                break
        return best

    # ---------------------------------------------------------- observation
    def _wide_obs(self, base: np.ndarray) -> np.ndarray:
        parts = [np.asarray(base[:OBS_SIZE], dtype=np.float32)]
        if self.extra_obs:
            o = self._obs
            x = o[OBS_SIZE:]
            x[:] = 0.0
            move, level, ik = self._last
            x[0] = 1.0 if move == REFINE or (self.aimed_refine and move == AIMED) else 0.0
            x[1] = self._r_succ
            x[2] = min(max(self._r_gain, -1.0), 1.0)
            if level >= 0:
                x[3 + (level if self.acceptance_control else 0)] = 1.0
                x[7 + (ik if self.intensity_control else 0)] = 1.0
            if self._es is not None:
                x[11] = min(float(self._es.sigma) / REFINE_SIGMA0, 1.0)
                x[12] = 1.0 if self._es_anchor is self._current else 0.0
            parts.append(x.copy())
        if self.aimed_refine:
            parts.append(np.array([1.0 if self._last[0] == AIMED else 0.0], np.float32))
        if self.greedy_move:
            last = self._last[0] == self.greedy_index
            parts.append(np.array([1.0 if last else 0.0], np.float32))
        if self.restart_move:
            pop_level = math.log2(self._pop / self.refine_popsize) / _POP_DOUBLINGS
            restarted = 1.0 if self._last[0] == self.restart_index else 0.0
            parts.append(np.array([restarted, min(max(pop_level, 0.0), 1.0)], np.float32))
        if self.sigma_control:
            oh = np.zeros(len(SIGMA_FACTORS), np.float32)
            if self._last_sigma >= 0:
                oh[self._last_sigma] = 1.0
            parts.append(oh)
        if self.scale_free_obs:
            parts.append(scale_free_features(self))
        if len(parts) == 1:
            return np.array(parts[0], dtype=np.float32)
        return np.concatenate(parts).astype(np.float32)


def make_env(
    env_id: str, scenario: Any, options: dict[str, Any] | None = None, **kwargs: Any
) -> UAVPathEnv:
    """An unwrapped env of ``env_id`` (:data:`ENV_IDS`) on ``scenario``.

    ``options`` are :class:`UAVPathWideEnv`'s own arguments (``refine``,
    ``start``, ...; ignored for ``UAVPath-v0``), ``kwargs`` every other env
    argument.  An unknown ``env_id`` raises ``ValueError``.
    """
    if env_id == "UAVPathWide-v0":
        return UAVPathWideEnv(scenario, **(options or {}), **kwargs)
    if env_id != "UAVPath-v0":
        raise ValueError(f"env must be one of {ENV_IDS}, got {env_id!r}")
    return UAVPathEnv(scenario, **kwargs)
