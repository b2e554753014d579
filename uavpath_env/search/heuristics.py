"""The twelve low-level heuristics K1–K6 and R1–R6 (paper §5.1.3, §5.2.1; SPEC §6).

Each heuristic is a function ``h(solution, ctx, rng) -> (points, Move)``: it
reads a :class:`Solution` (control points plus their §5 costs), never mutates
it, and returns new control points ``(n', 3)`` together with a :class:`Move`
that says what it did.  It is not pure: its random choices are drawn from
``rng``, whose state advances, so two calls may give different moves;
the same ``rng`` state gives the same move.  A heuristic that cannot act returns the
input points unchanged with ``Move.acted == False``.

Placement rules
---------------
- *Knowledge-based update* (K1): the interior control point of highest §5
  cost is replaced by a point between its neighbours (Eqs. 18–19):
  ``x* = x_{i-1} + k (x_{i+1} - x_{i-1}) + eps_x`` and likewise for ``y``,
  with ``k ~ U(0, 1)`` shared by both axes and ``eps_x, eps_y ~ U(-1, 1)``
  cells.  (The paper draws eps in ``[0, 1]``; a one-sided offset would drift
  every path north-east, so it is symmetric here.)
- *Knowledge-based insert* (K2): a point placed the same way between the two
  control points that bound the segment of highest §5 cost, inserted there.
- *Knowledge-based delete* (K3): the interior point of highest cost removed.
- *Random* update / insert / delete (R1–R3): a uniformly chosen interior
  point replaced by, or a uniformly chosen gap receiving, a point drawn
  uniformly over the terrain extent; or a uniformly chosen interior point
  removed.
- Every new point gets its altitude from the feasible band
  ``h(x, y) + U(d_min, d_max)``, capped at the scenario's ceiling, and its
  ``x, y`` clamped to the terrain extent.
- Under ``constraints="feasibility_first"`` (the default) "in a feasible
  region" (§5.1.3) holds for the threats and the clearance test too, with
  the same draws: the new point is moved horizontally out of any threat it
  falls in (to 1.1 times the radius it needs there) and its height is drawn
  from the part of the band that passes the 3 x 3 test of term 2
  (``_kernels.feasible_point``).  The §5 costs that choose a knowledge-based
  operator's point are the violation shares while the path is infeasible and
  the line-of-sight shares once it is feasible; where every point costs 0,
  the point is drawn uniformly (one ``integers`` draw, as a random
  operator's).  ``"weighted"`` keeps the paper's rules exactly.
- Combinations: K4/R4 insert or delete, K5/R5 insert, delete or update (each
  drawn uniformly among the operators that can act); K6/R6 *threshold*:
  insert when ``n < n_min``, delete when ``n > n_max``, otherwise an update,
  insert or delete drawn among those that keep ``n_min <= n <= n_max``.

Random numbers come from the generator passed in, in this order: the operator
(only when several can act), then a random operator's position (or a
knowledge-based one's where every point costs 0), then the new
point's uniforms in one ``rng.random`` call.  The move itself (the costliest
point or segment, the new point, the new array) is a compiled kernel
(``_moves.propose``); in the env it is fused with the evaluation of the new
path (:func:`propose_evaluate`).  Both give, bit for bit, the points that
drawing the numbers one at a time in Python gives (a test checks it).

Limits: no operator removes the source or destination or goes below 2
control points; inserts stop at ``ctx.n_cap`` control points (the number of
curve samples: more control points than samples cannot shape the curve).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from uavpath_env.model import _kernels
from uavpath_env.model.cost import Cost, CostModel
from uavpath_env.model.paths import as_control_points
from uavpath_env.model.rules import control_point_cap
from uavpath_env.model.scenario import Scenario
from uavpath_env.search import _moves

__all__ = [
    "HEURISTICS",
    "HEURISTIC_NAMES",
    "N_HEURISTICS",
    "HeuristicContext",
    "Move",
    "Solution",
    "apply_heuristic",
    "can_act",
    "propose_evaluate",
]

HEURISTIC_NAMES = ("K1", "K2", "K3", "K4", "K5", "K6", "R1", "R2", "R3", "R4", "R5", "R6")
HEURISTIC_LABELS = (
    "knowledge-based update",
    "knowledge-based insert",
    "knowledge-based delete",
    "knowledge-based insert-delete",
    "knowledge-based insert-delete-update",
    "knowledge-based threshold",
    "random update",
    "random insert",
    "random delete",
    "random insert-delete",
    "random insert-delete-update",
    "random threshold",
)
N_HEURISTICS = 12

UPDATE, INSERT, DELETE = "update", "insert", "delete"


@dataclass(frozen=True, slots=True)
class Move:
    """What a heuristic did.

    Attributes
    ----------
    heuristic : int
        Action index 0..11 (SPEC §6 order).
    op : str
        ``"update"``, ``"insert"``, ``"delete"`` or ``"none"``.
    index : int
        Index of the control point updated, inserted or deleted (-1: none).
    """

    heuristic: int
    op: str
    index: int

    @property
    def acted(self) -> bool:
        """Whether the heuristic changed the path."""
        return self.op != "none"


@dataclass
class Solution:
    """Control points with their cost and their §5 attributions.

    Attributes
    ----------
    points : (n, 3) float64, read-only
    cost : Cost
    segment_cost : (n - 1,) float64
        The §5 cost of each segment (length excluded; the sum of its samples'
        weighted penalties, ``CostDetail.segment_cost``).
    """

    points: np.ndarray
    cost: Cost
    segment_cost: np.ndarray
    _point_cost: np.ndarray | None = field(default=None, repr=False)

    @property
    def n(self) -> int:
        """Number of control points."""
        return int(self.points.shape[0])

    @property
    def point_cost(self) -> np.ndarray:
        """(n,) §5 cost of each control point (sum of its two segments; 0 at the ends)."""
        if self._point_cost is None:
            seg = self.segment_cost
            pc = np.zeros(self.n)
            pc[1:-1] = seg[:-1] + seg[1:]
            self._point_cost = pc
        return self._point_cost


class HeuristicContext:
    """What the heuristics need to know about one scenario.

    Parameters
    ----------
    scenario : Scenario
    model : CostModel, optional
        Used by :meth:`solution` to evaluate points; built when omitted.
    feasible_moves : bool
        Under ``constraints="feasibility_first"``, place new points in the
        feasible region (outside threats, passing the 3 x 3 clearance test;
        the module docstring).  ``False`` keeps the paper's placement (an
        ablation switch); ``"weighted"`` scenarios always keep it.
    """

    def __init__(
        self, scenario: Scenario, model: CostModel | None = None, *, feasible_moves: bool = True
    ) -> None:
        self.scenario = scenario
        self.model = model if model is not None else CostModel(scenario)
        t = scenario.terrain
        self.terrain = t
        self.x_max, self.y_max = t.x_max, t.y_max
        self.cell = t.cell_size
        self.d_min, self.d_max = scenario.d_min, scenario.d_max
        self.ceiling = scenario.ceiling
        self.n_min, self.n_max = scenario.n_min, scenario.n_max
        self.n_cap = control_point_cap(scenario)
        self._h = t.heights
        k = self.model.kernel_args
        self._karrays = (k.heights, k.visibility, k.slopes, k.weights, k.threats)
        self.feasibility_first = k.mode == _kernels.MODE_FEASIBILITY_FIRST
        self.feasible_moves = bool(feasible_moves) and self.feasibility_first
        self._prm = np.concatenate(
            [
                [self.x_max, self.y_max, self.ceiling, 1.0 if self.feasible_moves else 0.0],
                k.cprm,
            ]
        )
        self._ops: dict[tuple[int, int], tuple[str, ...]] = {}
        self._masks: dict[int, np.ndarray] = {}

    def solution(self, points: np.ndarray) -> Solution:
        """Evaluate ``points`` (counted by the cost model) into a :class:`Solution`."""
        return self._solution(np.array(as_control_points(points)))

    def _solution(self, P: np.ndarray) -> Solution:
        """Fast path for a fresh, valid C-contiguous float64 ``(n, 3)`` array (kept, frozen)."""
        cost, segc = self.model._evaluate_segments(P)
        P.setflags(write=False)
        return Solution(P, cost, segc)

    def mask(self, n: int) -> np.ndarray:
        """``(12,)`` bool, read-only: which heuristics can act on ``n`` control points."""
        m = self._masks.get(n)
        if m is None:
            m = np.array([bool(available_ops(a, n, self)) for a in range(N_HEURISTICS)])
            m.setflags(write=False)
            self._masks[n] = m
        return m


# ------------------------------------------------------------ elementary ops
def _possible(op: str, n: int, ctx: HeuristicContext) -> bool:
    if op == INSERT:
        return n < ctx.n_cap
    return n >= 3  # update and delete need an interior point


def _threshold_ops(n: int, ctx: HeuristicContext) -> tuple[str, ...]:
    if n < ctx.n_min:
        return (INSERT,) if _possible(INSERT, n, ctx) else ()
    if n > ctx.n_max:
        return (DELETE,) if _possible(DELETE, n, ctx) else ()
    ops = []
    if _possible(UPDATE, n, ctx):
        ops.append(UPDATE)
    if n + 1 <= ctx.n_max and _possible(INSERT, n, ctx):
        ops.append(INSERT)
    if n - 1 >= ctx.n_min and _possible(DELETE, n, ctx):
        ops.append(DELETE)
    return tuple(ops)


_OP_SETS: dict[int, tuple[str, ...] | None] = {
    0: (UPDATE,),
    1: (INSERT,),
    2: (DELETE,),
    3: (INSERT, DELETE),
    4: (INSERT, DELETE, UPDATE),
    5: None,
}


def available_ops(action: int, n: int, ctx: HeuristicContext) -> tuple[str, ...]:
    """Elementary operators heuristic ``action`` may apply to ``n`` control points."""
    key = (action, n)
    ops = ctx._ops.get(key)
    if ops is None:
        base = _OP_SETS[action % 6]
        if base is None:
            ops = _threshold_ops(n, ctx)
        else:
            ops = tuple(op for op in base if _possible(op, n, ctx))
        ctx._ops[key] = ops
    return ops


def can_act(action: int, n: int, ctx: HeuristicContext) -> bool:
    """Whether heuristic ``action`` can change a path of ``n`` control points."""
    return bool(available_ops(action, n, ctx))


_OP_CODE = {UPDATE: _moves.OP_UPDATE, INSERT: _moves.OP_INSERT, DELETE: _moves.OP_DELETE}
_NO_DRAWS = np.empty(0)


def _choose_op(action: int, n: int, ctx: HeuristicContext, rng: np.random.Generator) -> str | None:
    """The elementary operator of ``action`` on ``n`` points, or ``None`` when none can act.

    Uniform among the operators that can act; ``rng`` is drawn from only when
    there are several.
    """
    ops = available_ops(action, n, ctx)
    if not ops:
        return None
    return ops[0] if len(ops) == 1 else ops[int(rng.integers(len(ops)))]


def _segment_costs(sol: Solution) -> np.ndarray:
    """The solution's segment costs, checked against its number of points.

    The compiled kernel trusts its lengths, so a wrong shape raises here.
    """
    seg = sol.segment_cost
    if seg is None or seg.shape != (sol.n - 1,):
        raise ValueError(
            f"solution.segment_cost must have shape ({sol.n - 1},) for its {sol.n} "
            f"control points, got {None if seg is None else seg.shape}"
        )
    return seg


def _draws(
    op: str, knowledge: bool, n: int, rng: np.random.Generator, seg: np.ndarray | None = None
) -> tuple[int, np.ndarray]:
    """The random numbers of one move, drawn in the documented order.

    A random operator first draws its position (``integers``), and so does a
    knowledge-based one whose every point costs 0 (``seg`` given and all
    zero: SPEC §5 in ``feasibility_first``); a new point then takes its
    uniforms in one call — ``(k, eps_x, eps_y, z)`` between two points
    (Eqs. 18–19), ``(x, y, z)`` anywhere — the same stream as drawing them
    one at a time.  Returns the position (-1: chosen by cost) and the
    uniforms.
    """
    pos = -1
    if not knowledge or (seg is not None and not seg.any()):
        pos = int(rng.integers(1, n)) if op == INSERT else int(rng.integers(1, n - 1))
    u = _NO_DRAWS if op == DELETE else rng.random(4 if knowledge else 3)
    return pos, u


def _apply_op(
    op: str, knowledge: bool, sol: Solution, ctx: HeuristicContext, rng: np.random.Generator
) -> tuple[np.ndarray, int]:
    P = sol.points
    n = P.shape[0]
    seg = _segment_costs(sol) if knowledge else _NO_DRAWS  # random moves read only the points
    pos, u = _draws(op, knowledge, n, rng, seg if knowledge and ctx.feasibility_first else None)
    return _moves.propose(
        P, seg, _OP_CODE[op], knowledge, pos, u, ctx._h, ctx._karrays[4], ctx._prm
    )


def propose_evaluate(
    action: int, sol: Solution, ctx: HeuristicContext, rng: np.random.Generator
) -> tuple[str, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """:func:`apply_heuristic` and the evaluation of its result in one compiled call.

    The same random draws, points and cost as ``apply_heuristic`` followed by
    ``ctx.model`` evaluation (counted there).  Returns the operator, the new
    points ``(n', 3)``, the kernel result row (``RES_LEN``,) and the new
    path's segment costs ``(n' - 1,)``; ``("none", None, None, None)`` when
    the heuristic cannot act.
    """
    P = sol.points
    n = P.shape[0]
    op = _choose_op(action, n, ctx, rng)
    if op is None:
        return "none", None, None, None
    knowledge = action < 6
    seg0 = _segment_costs(sol) if knowledge else _NO_DRAWS
    pos, u = _draws(op, knowledge, n, rng, seg0 if knowledge and ctx.feasibility_first else None)
    model = ctx.model
    res = np.empty(_kernels.RES_LEN)
    H, V, Gr, weights, threats = ctx._karrays
    n_new = n + 1 if op == INSERT else n - 1 if op == DELETE else n
    pts, seg = _moves.propose_evaluate(
        P,
        seg0,
        _OP_CODE[op],
        knowledge,
        pos,
        u,
        model.design(n_new),
        model.greville(n_new),
        H,
        V,
        Gr,
        weights,
        threats,
        ctx._prm,
        *model.scratch,
        res,
    )
    model.n_evaluations += 1
    return op, pts, res, seg


def apply_heuristic(
    action: int, solution: Solution, ctx: HeuristicContext, rng: np.random.Generator
) -> tuple[np.ndarray, Move]:
    """Apply heuristic ``action`` (0..11) to ``solution``.

    Returns
    -------
    points : (n', 3) float64 ndarray
        New control points (a new array; the input's when nothing was done).
    move : Move
    """
    op = _choose_op(action, solution.n, ctx, rng)
    if op is None:
        return solution.points, Move(action, "none", -1)
    pts, idx = _apply_op(op, action < 6, solution, ctx, rng)
    return pts, Move(action, op, idx)


def _make(
    action: int,
) -> Callable[[Solution, HeuristicContext, np.random.Generator], tuple[np.ndarray, Move]]:
    def h(
        solution: Solution, ctx: HeuristicContext, rng: np.random.Generator
    ) -> tuple[np.ndarray, Move]:
        return apply_heuristic(action, solution, ctx, rng)

    h.__name__ = HEURISTIC_NAMES[action]
    h.__qualname__ = HEURISTIC_NAMES[action]
    h.__doc__ = f"{HEURISTIC_NAMES[action]}: {HEURISTIC_LABELS[action]} (action {action})."
    return h


#: The heuristics as functions, in action order.
HEURISTICS = tuple(_make(a) for a in range(N_HEURISTICS))
K1, K2, K3, K4, K5, K6, R1, R2, R3, R4, R5, R6 = HEURISTICS
