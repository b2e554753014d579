"""The paper's heuristic selection mechanisms (§5.2; SPEC §7) and fixed baselines.

======  =======================================  ===========================
name    selection                                evaluations per step
======  =======================================  ===========================
SR      uniform at random, every step            1
RD      a random heuristic, kept while it        1
        improves, then another random one
RPD     a random permutation, each heuristic     1
        kept while it improves, then the next
GR      look ahead all heuristics, apply the     12 (every heuristic)
        best candidate
SCF     argmax of the choice function            1
RCF     look ahead the top ``proportion`` of     3 (``proportion=0.25``)
        the choice-function ranking, apply the
        best of them
OCF     roulette wheel on the choice function    1
FIXED   always the same heuristic                1
======  =======================================  ===========================

"Improves" is the env's ``info["improved"]``: the candidate's total cost is
below the current solution's (whether or not the acceptance kept it).

Masks: when bound to an env, every selector except FIXED chooses among the
heuristics that ``env.unwrapped.action_masks()`` allows, so no step is spent
on a heuristic that cannot act (e.g. a delete on a path at ``n_min``).  When
no heuristic is allowed, or the selector is not bound, all twelve are
candidates.  Ties are broken towards the lowest action index everywhere.

The choice function (Cowling, Kendall & Soubeiga 2001; paper Eqs. 20–23) is
kept recursively, with time measured in cost evaluations (SPEC §7) so that
seeded runs repeat exactly; see :class:`ChoiceFunctionSelector`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from agents.base import HEURISTIC_NAMES, N_HEURISTICS, Selector
from uavpath_env.model.validation import is_int

__all__ = [
    "ChoiceFunctionSelector",
    "FixedHeuristic",
    "Greedy",
    "RandomDescent",
    "RandomPermutationDescent",
    "SELECTORS",
    "RankedChoiceFunction",
    "RouletteChoiceFunction",
    "SimpleRandom",
    "StraightChoiceFunction",
]


class SimpleRandom(Selector):
    """SR: a heuristic drawn uniformly (among the allowed ones) at every step."""

    selector = "SR"

    def _select(self) -> int:
        valid = self.valid_actions()
        return int(valid[self.rng.integers(valid.size)])


class RandomDescent(Selector):
    """RD: a random heuristic, applied again as long as it improves.

    After a step that does not improve (``info["improved"]`` false), the next
    heuristic is drawn uniformly among the *other* allowed heuristics (the one
    that just failed is excluded when there is a choice).

    Attributes
    ----------
    current : int or None
        The heuristic being descended with; ``None`` until the next draw.
    """

    selector = "RD"

    def _on_reset(self) -> None:
        self.current: int | None = None
        self._failed: int | None = None

    def _on_observe(self, action: int, info: Mapping[str, Any], spent: int) -> None:
        if not bool(info.get("improved", False)):
            self._failed = action
            self.current = None

    def _select(self) -> int:
        valid = self.valid_actions()
        if self.current is None or self.current not in valid:
            pool = valid[valid != self._failed] if valid.size > 1 else valid
            if pool.size == 0:
                pool = valid
            self.current = int(pool[self.rng.integers(pool.size)])
        return self.current


class RandomPermutationDescent(Selector):
    """RPD: walk a random permutation of the heuristics, descending with each.

    A permutation of the twelve heuristics is drawn at :meth:`reset`; the
    current one is applied again as long as it improves, then the walk moves
    to the next entry, cycling back to the start of the same permutation
    (paper: "the selected permutation is repeated").  Entries that cannot
    act are skipped.

    Attributes
    ----------
    permutation : (12,) int ndarray
    position : int
        Index into :attr:`permutation` of the current heuristic.
    """

    selector = "RPD"

    def _on_reset(self) -> None:
        self.permutation = self.rng.permutation(self.n_actions)
        self.position = 0

    def _on_observe(self, action: int, info: Mapping[str, Any], spent: int) -> None:
        if not bool(info.get("improved", False)):
            self.position = (self.position + 1) % self.n_actions

    def _select(self) -> int:
        valid = set(self.valid_actions().tolist())
        for _ in range(self.n_actions):
            a = int(self.permutation[self.position])
            if a in valid:
                return a
            self.position = (self.position + 1) % self.n_actions
        return int(self.permutation[self.position])


class Greedy(Selector):
    """GR: apply every allowed heuristic to the current solution, keep the best.

    ``env.unwrapped.lookahead`` evaluates one candidate per heuristic (12 cost
    evaluations per step when all can act); the step then applies the
    candidate of lowest total cost (lowest index on ties) without a new
    evaluation.  Whether it replaces the current solution is up to the
    acceptance criterion (with OI/IE the greedy step is "applied as long as
    there is improvement", paper §5.2).

    Attributes
    ----------
    last_candidates : (k,) int ndarray or None
        The heuristics looked ahead at the last :meth:`predict`.
    last_costs : (k,) float ndarray or None
        Their candidates' total costs (``inf`` where one could not act).
    """

    selector = "GR"
    needs_env = True

    def _on_reset(self) -> None:
        self.last_candidates: np.ndarray | None = None
        self.last_costs: np.ndarray | None = None

    def _best_of(self, candidates: np.ndarray) -> int:
        costs = np.asarray(self.env.lookahead([int(a) for a in candidates]), dtype=np.float64)
        self.last_candidates, self.last_costs = candidates, costs
        return int(candidates[int(np.argmin(costs))])

    def _select(self) -> int:
        return self._best_of(self.valid_actions())


class ChoiceFunctionSelector(Selector):
    """Shared state of SCF, RCF and OCF: the choice function of Eqs. 20–23.

    With ``I = -info["delta"]`` the improvement of a step (positive is
    better) and ``T = max(1, info["step_evaluations"])`` its cost in
    evaluations, observing heuristic ``j`` after heuristic ``k`` updates::

        f1[j]    <- I / T + alpha * f1[j]                         (Eq. 20)
        f2[k, j] <- (I_k + I) / (T_k + T) + beta * f2[k, j]       (Eq. 21)
        called[j] <- clock

    where ``I_k, T_k`` belong to the step of ``k`` just before (Cowling et
    al.: the pair's change over the time taken by both).  This equals the
    sums ``sum_n alpha^(n-1) I_n / T_n`` of the paper.  Then::

        f3[j] = clock - called[j]        (evaluations since j was applied, Eq. 22)
        F[j]  = alpha f1[j] + beta f2[last, j] + delta f3[j]      (Eq. 23)

    ``f2`` is left out of ``F`` before the first step.  Everything starts at
    zero, so the first steps apply every allowed heuristic once in index
    order (equal ``F``, growing ``f3`` for the untried ones).

    Parameters (the defaults):

    - ``alpha = 0.9``: a heuristic's own record fades over ~10 calls, so a
      heuristic that has stopped improving loses its lead within a few calls
      (the rate Cowling et al. and most later choice-function work use).
    - ``beta = 0.1``: the pair term is a weak tie-breaker; with 144 pairs it
      is rarely observed and mostly noise.
    - ``delta = 1e-2`` per evaluation: on this cost scale a useful step
      improves the total by ~1e-3..1e-2 and a bad candidate worsens it by
      ~1e-2..1e-1, while almost every candidate is worse (SR-IE finds ~10
      improving candidates in 1000 steps), so diversification pays: ``f3``
      lifts a heuristic that failed once (``alpha*f1 ~ -1e-2``) back to the
      top after a few evaluations.  Measured on the four benchmark
      scenarios (12 seeds, 1000 evaluations, mean best total): SCF-IE
      0.0086 with ``delta = 1e-3`` against 0.0065 with ``1e-2``; OCF-IE
      0.0076 against 0.0066.

    :param alpha: weight of, and decay of, the individual performance ``f1``.
    :param beta: weight of, and decay of, the pair performance ``f2``.
    :param delta: weight of ``f3`` per cost evaluation.

    Attributes
    ----------
    f1 : (12,) float ndarray
    f2 : (12, 12) float ndarray
        ``f2[k, j]``: ``j`` applied right after ``k``.
    called : (12,) int ndarray
        :attr:`clock` when each heuristic was last applied (0 at reset).
    """

    def __init__(
        self,
        acceptance: str = "IE",
        *,
        alpha: float = 0.9,
        beta: float = 0.1,
        delta: float = 1e-2,
        rng: np.random.Generator | None = None,
        use_masks: bool = True,
    ) -> None:
        for pname, v in (("alpha", alpha), ("beta", beta), ("delta", delta)):
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{pname} must be a finite number >= 0, got {v!r}")
        self.alpha, self.beta, self.delta = float(alpha), float(beta), float(delta)
        super().__init__(acceptance, rng=rng, use_masks=use_masks)

    def _on_reset(self) -> None:
        n = self.n_actions
        self.f1 = np.zeros(n)
        self.f2 = np.zeros((n, n))
        self.called = np.zeros(n, dtype=np.int64)
        self._prev_it: tuple[float, int] | None = None

    def _on_observe(self, action: int, info: Mapping[str, Any], spent: int) -> None:
        if not 0 <= action < self.n_actions:
            return
        gain = -float(info.get("delta", 0.0))
        if not math.isfinite(gain):
            gain = 0.0
        self.f1[action] = gain / spent + self.alpha * self.f1[action]
        k = self.last_action
        if k is not None and 0 <= k < self.n_actions and self._prev_it is not None:
            gain_k, spent_k = self._prev_it
            self.f2[k, action] = (gain_k + gain) / (spent_k + spent) + self.beta * self.f2[
                k, action
            ]
        self.called[action] = self.clock
        self._prev_it = (gain, spent)

    def f3(self) -> np.ndarray:
        """(12,) int ndarray: evaluations since each heuristic was last applied."""
        return self.clock - self.called

    def scores(self) -> np.ndarray:
        """(12,) float ndarray: the choice function ``F`` of every heuristic now."""
        F = self.alpha * self.f1 + self.delta * self.f3()
        if self.last_action is not None and 0 <= self.last_action < self.n_actions:
            F = F + self.beta * self.f2[self.last_action]
        return F


class StraightChoiceFunction(ChoiceFunctionSelector):
    """SCF: the allowed heuristic of highest choice function ``F``."""

    selector = "SCF"

    def _select(self) -> int:
        valid = self.valid_actions()
        F = self.scores()[valid]
        return int(valid[int(np.argmax(F))])


class RankedChoiceFunction(ChoiceFunctionSelector):
    """RCF: rank by ``F``, look ahead the top ``proportion``, apply the best.

    The top ``ceil(proportion * n_allowed)`` heuristics (3 of 12 with the
    default 0.25; at least 1) are evaluated through
    ``env.unwrapped.lookahead``, and the step applies the candidate of lowest
    cost (the higher-ranked on ties).  The step costs that many evaluations,
    which the choice function's ``T`` accounts for.

    :param proportion: share of the ranking that is looked ahead, in (0, 1].

    Attributes
    ----------
    last_candidates, last_costs : ndarray or None
        As in :class:`Greedy`, ranked best first.
    """

    selector = "RCF"
    needs_env = True

    def __init__(self, acceptance: str = "IE", *, proportion: float = 0.25, **kwargs: Any) -> None:
        if not (isinstance(proportion, int | float) and 0 < proportion <= 1):
            raise ValueError(f"proportion must be in (0, 1], got {proportion!r}")
        self.proportion = float(proportion)
        super().__init__(acceptance, **kwargs)

    def _on_reset(self) -> None:
        super()._on_reset()
        self.last_candidates: np.ndarray | None = None
        self.last_costs: np.ndarray | None = None

    def ranking(self) -> np.ndarray:
        """Allowed heuristics by decreasing ``F`` (lowest index first on ties)."""
        valid = self.valid_actions()
        order = np.argsort(-self.scores()[valid], kind="stable")
        return valid[order]

    def n_lookahead(self, n_allowed: int) -> int:
        """How many of ``n_allowed`` heuristics are looked ahead."""
        return max(1, min(n_allowed, math.ceil(self.proportion * n_allowed - 1e-9)))

    def _select(self) -> int:
        ranked = self.ranking()
        top = ranked[: self.n_lookahead(ranked.size)]
        costs = np.asarray(self.env.lookahead([int(a) for a in top]), dtype=np.float64)
        self.last_candidates, self.last_costs = top, costs
        return int(top[int(np.argmin(costs))])


class RouletteChoiceFunction(ChoiceFunctionSelector):
    """OCF: draw a heuristic with probability proportional to its shifted ``F``.

    Weights over the allowed heuristics are
    ``w = F - min(F) + eps`` with ``eps = 0.01 * (max(F) - min(F))``, so the
    worst heuristic keeps about 1% of the best one's weight, and all are
    equally likely when their ``F`` are equal.
    """

    selector = "OCF"

    def probabilities(self) -> np.ndarray:
        """(12,) float ndarray: the selection probability of every heuristic now."""
        valid = self.valid_actions()
        F = self.scores()[valid]
        spread = float(F.max() - F.min())
        w = np.ones(valid.size) if not spread > 0 else F - F.min() + 0.01 * spread
        p = np.zeros(self.n_actions)
        p[valid] = w / w.sum()
        return p

    def _select(self) -> int:
        return int(self.rng.choice(self.n_actions, p=self.probabilities()))


class FixedHeuristic(Selector):
    """FIXED-<H>: always the same heuristic (a baseline; masks are not consulted).

    :param action: the heuristic, an action index 0..11 or a name ``"K1"``..``"R6"``.

    Its :attr:`name` is ``"FIXED-K1"`` with IE acceptance and
    ``"FIXED-K1-OI"`` (etc.) otherwise.
    """

    def __init__(
        self, action: int | str, acceptance: str = "IE", *, rng: np.random.Generator | None = None
    ) -> None:
        if isinstance(action, str):
            key = action.upper()
            if key not in HEURISTIC_NAMES:
                raise ValueError(f"unknown heuristic {action!r}; valid: {list(HEURISTIC_NAMES)}")
            action = HEURISTIC_NAMES.index(key)
        if not is_int(action) or not 0 <= int(action) < N_HEURISTICS:
            raise ValueError(
                f"action must be in 0..{N_HEURISTICS - 1} or one of "
                f"{list(HEURISTIC_NAMES)}, got {action!r}"
            )
        self.action = int(action)
        self.selector = f"FIXED-{HEURISTIC_NAMES[self.action]}"
        super().__init__(acceptance, rng=rng, use_masks=False)

    @property
    def name(self) -> str:
        """The baseline's label: ``"FIXED-K1"`` under IE, ``"FIXED-K1-OI"`` (etc.) otherwise."""
        return self.selector if self.acceptance == "IE" else f"{self.selector}-{self.acceptance}"

    def _select(self) -> int:
        return self.action


#: Selection mechanisms in the paper's Table 4 order.
SELECTORS: dict[str, type[Selector]] = {
    "SR": SimpleRandom,
    "RD": RandomDescent,
    "RPD": RandomPermutationDescent,
    "GR": Greedy,
    "SCF": StraightChoiceFunction,
    "RCF": RankedChoiceFunction,
    "OCF": RouletteChoiceFunction,
}
