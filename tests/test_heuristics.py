"""The twelve low-level heuristics K1–K6, R1–R6 (SPEC §5–§6, paper Eqs. 18–19).

Properties over many seeded applications on the four shipped benchmark
scenarios and random ones, the knowledge-based placement against a naive
argmax over ``CostModel.evaluate_detailed``, and frequency checks that the
random choices are uniform.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import uavpath_env as ue
from uavpath_env.search.heuristics import (
    HEURISTIC_NAMES,
    HEURISTICS,
    N_HEURISTICS,
    HeuristicContext,
    Move,
    apply_heuristic,
    available_ops,
    can_act,
)

K1, K2, K3, K4, K5, K6, R1, R2, R3, R4, R5, R6 = range(12)
KNOWLEDGE = range(6)
#: Elementary operators each action may apply (K6/R6: the threshold rule, below).
OPS = {
    0: {"update"},
    1: {"insert"},
    2: {"delete"},
    3: {"insert", "delete"},
    4: {"insert", "delete", "update"},
    5: {"insert", "delete", "update"},
}
P_MIN = 1e-3  # chi-square / KS acceptance level
PROP = settings(max_examples=250, deadline=None)


# ----------------------------------------------------------------------------
# scenarios and contexts (built once)
# ----------------------------------------------------------------------------


@functools.cache
def scenarios() -> tuple[ue.Scenario, ...]:
    """The paper's operators exactly: every scenario in ``constraints="weighted"``
    (the feasibility-first placement is tested in tests/test_feasibility.py)."""
    return tuple(s.with_(constraints="weighted") for s in _scenarios())


def _scenarios() -> tuple[ue.Scenario, ...]:
    bench = tuple(ue.benchmark_scenarios())
    rough = ue.random_scenario(np.random.default_rng(7), size=48, kind="rough", name="rand-rough")
    # a random one with a tight threshold band, a non-unit cell and its own band
    smooth = ue.random_scenario(
        np.random.default_rng(11),
        size=40,
        kind="smooth",
        name="rand-band",
        n_min=4,
        n_max=8,
        d_min=2.0,
        d_max=9.0,
    )
    t = smooth.terrain
    cell2 = ue.Terrain(t.heights, cell_size=2.5)
    scaled = ue.Scenario(
        terrain=cell2,
        source=(3.0, 4.0, float(cell2.height(3.0, 4.0)) + 5.0),
        destination=(
            cell2.x_max - 3.0,
            cell2.y_max - 2.0,
            float(cell2.height(cell2.x_max - 3.0, cell2.y_max - 2.0)) + 5.0,
        ),
        threats=[ue.Threat(centre=(50.0, 50.0, 30.0), radius=20.0)],
        n_min=4,
        n_max=8,
        name="rand-cell2.5",
    )
    return (*bench, rough, smooth, scaled)


@functools.cache
def context(i: int) -> HeuristicContext:
    return HeuristicContext(scenarios()[i])


N_SCEN = len(scenarios())
#: A scenario, a path of ``n`` points (its own seed), a heuristic and the generator's seed.
MOVES = given(
    i=st.integers(0, N_SCEN - 1),
    n=st.integers(2, 20),
    action=st.integers(0, 11),
    path_seed=st.integers(0, 2**32 - 1),
    seed=st.integers(0, 2**32 - 1),
)


def solution(i: int, n: int, seed: int):
    ctx = context(i)
    # a seed stream of its own, so a path never repeats an operator's draws
    P = ue.initial_path(ctx.scenario, n, np.random.default_rng([seed, 7919]))
    return ctx, ctx.solution(P)


def threshold_ops(n: int, ctx: HeuristicContext) -> set[str]:
    """Naive K6/R6 rule: insert below n_min, delete above n_max, else stay inside."""
    if n < ctx.n_min:
        return {"insert"}
    if n > ctx.n_max:
        return {"delete"}
    ops = set()
    if n >= 3:
        ops.add("update")
    if n + 1 <= ctx.n_max and n < ctx.n_cap:
        ops.add("insert")
    if n - 1 >= ctx.n_min and n >= 3:
        ops.add("delete")
    return ops


def expected_ops(action: int, n: int, ctx: HeuristicContext) -> set[str]:
    if action % 6 == 5:
        return threshold_ops(n, ctx)
    ops = set(OPS[action % 6])
    if n < 3:
        ops -= {"update", "delete"}
    if n >= ctx.n_cap:
        ops.discard("insert")
    return ops


def new_point_ok(ctx: HeuristicContext, q: np.ndarray) -> None:
    """A new point lies in the extent, in the feasible band or at the ceiling."""
    x, y, z = q
    assert 0.0 <= x <= ctx.x_max and 0.0 <= y <= ctx.y_max, q
    h = float(ctx.terrain.height(x, y))
    in_band = h + ctx.d_min - 1e-9 <= z <= h + ctx.d_max + 1e-9
    assert in_band or z == ctx.ceiling, (q, h, ctx.d_min, ctx.d_max, ctx.ceiling)
    assert z <= ctx.ceiling


def check_application(ctx: HeuristicContext, sol, action: int, seed: int):
    """Apply once and check every §6 property; return (points, move)."""
    P0 = sol.points.copy()
    n = sol.n
    assert not sol.points.flags.writeable
    pts, move = apply_heuristic(action, sol, ctx, np.random.default_rng(seed))

    # input untouched, output finite and inside
    np.testing.assert_array_equal(sol.points, P0)
    assert isinstance(move, Move) and move.heuristic == action
    assert pts.ndim == 2 and pts.shape[1] == 3 and pts.shape[0] >= 2
    assert np.isfinite(pts).all()
    np.testing.assert_array_equal(pts[0], P0[0])
    np.testing.assert_array_equal(pts[-1], P0[-1])
    assert (pts[:, 0] >= 0).all() and (pts[:, 0] <= ctx.x_max).all()
    assert (pts[:, 1] >= 0).all() and (pts[:, 1] <= ctx.y_max).all()
    assert (pts[:, 2] <= ctx.ceiling).all()

    # acted <=> a different array; op agrees with the action and can_act
    ops = expected_ops(action, n, ctx)
    assert can_act(action, n, ctx) == bool(ops)
    if not move.acted:
        assert move.op == "none" and move.index == -1
        assert pts is sol.points
        assert not ops, (HEURISTIC_NAMES[action], n, ops)
        return pts, move
    assert move.op in ops, (HEURISTIC_NAMES[action], n, move.op, ops)
    assert pts is not sol.points and not np.shares_memory(pts, sol.points)

    j = move.index
    if move.op == "update":
        assert pts.shape == P0.shape and 1 <= j <= n - 2
        np.testing.assert_array_equal(np.delete(pts, j, 0), np.delete(P0, j, 0))
        assert not np.array_equal(pts[j], P0[j])
        new_point_ok(ctx, pts[j])
    elif move.op == "insert":
        assert pts.shape[0] == n + 1 and 1 <= j <= n - 1
        np.testing.assert_array_equal(np.delete(pts, j, 0), P0)
        new_point_ok(ctx, pts[j])
    else:
        assert move.op == "delete"
        assert pts.shape[0] == n - 1 and 1 <= j <= n - 2
        np.testing.assert_array_equal(np.delete(P0, j, 0), pts)

    if action % 6 == 5:  # threshold operators
        n2 = pts.shape[0]
        if n < ctx.n_min:
            assert n2 == n + 1
        elif n > ctx.n_max:
            assert n2 == n - 1
        else:
            assert ctx.n_min <= n2 <= ctx.n_max
    return pts, move


# ----------------------------------------------------------------------------
# properties of every heuristic
# ----------------------------------------------------------------------------


def test_heuristic_table():
    assert N_HEURISTICS == 12 == len(HEURISTICS) == len(HEURISTIC_NAMES)
    assert HEURISTIC_NAMES == (
        "K1",
        "K2",
        "K3",
        "K4",
        "K5",
        "K6",
        "R1",
        "R2",
        "R3",
        "R4",
        "R5",
        "R6",
    )
    ctx, sol = solution(0, 6, 0)
    for a, h in enumerate(HEURISTICS):
        assert h.__name__ == HEURISTIC_NAMES[a]
        p1, m1 = h(sol, ctx, np.random.default_rng(5))
        p2, m2 = apply_heuristic(a, sol, ctx, np.random.default_rng(5))
        np.testing.assert_array_equal(p1, p2)
        assert m1 == m2


@pytest.mark.parametrize("i", range(N_SCEN), ids=lambda i: scenarios()[i].name)
def test_properties_seeded_loop(i):
    """Every heuristic, every n in 2..20, a few seeds, on each scenario."""
    ctx = context(i)
    acted = np.zeros(N_HEURISTICS, int)
    for n in range(2, 21):
        for seed in range(3):
            _, sol = solution(i, n, 1000 * n + seed)
            for a in range(N_HEURISTICS):
                _, move = check_application(ctx, sol, a, seed)
                acted[a] += move.acted
    assert (acted > 0).all()


@PROP
@MOVES
def test_properties_hypothesis(i, n, action, path_seed, seed):
    ctx, sol = solution(i, n, path_seed)
    p1, m1 = check_application(ctx, sol, action, seed)
    # same generator state -> identical output
    p2, m2 = apply_heuristic(action, sol, ctx, np.random.default_rng(seed))
    np.testing.assert_array_equal(p1, p2)
    assert m1 == m2


@pytest.mark.parametrize("i", [0, 2, 5], ids=lambda i: scenarios()[i].name)
def test_properties_along_random_walks(i):
    """Chains of accepted moves reach paths far from the initial one (edges, many points)."""
    ctx = context(i)
    rng = np.random.default_rng(i)
    for walk in range(4):
        _, sol = solution(i, int(rng.integers(2, 21)), walk)
        for _ in range(150):
            a = int(rng.integers(N_HEURISTICS))
            pts, _ = check_application(ctx, sol, a, int(rng.integers(2**31)))
            sol = ctx.solution(pts)


def test_points_on_the_border_and_ceiling():
    """Neighbours on the extent's corners and at the ceiling: new points get clamped."""
    ctx = context(0)
    s = ctx.scenario
    c = ctx.ceiling
    P = np.array(
        [
            s.source,
            [0.0, 0.0, c],
            [0.0, ctx.y_max, c],
            [ctx.x_max, ctx.y_max, c],
            [ctx.x_max, 0.0, c],
            [0.0, 0.0, c],
            s.destination,
        ]
    )
    sol = ctx.solution(P)
    for seed in range(200):
        for a in range(N_HEURISTICS):
            check_application(ctx, sol, a, seed)


def test_same_seed_same_output_and_different_seed_differs():
    for i in range(N_SCEN):
        ctx, sol = solution(i, 7, i)
        for a in range(N_HEURISTICS):
            outs = [apply_heuristic(a, sol, ctx, np.random.default_rng(42)) for _ in range(2)]
            np.testing.assert_array_equal(outs[0][0], outs[1][0])
            assert outs[0][1] == outs[1][1]
            if a not in (K3,):  # K3 is deterministic (delete the argmax)
                others = [
                    apply_heuristic(a, sol, ctx, np.random.default_rng(s))[0] for s in range(5)
                ]
                assert any(
                    o.shape != outs[0][0].shape or not np.array_equal(o, outs[0][0]) for o in others
                ), HEURISTIC_NAMES[a]


def test_input_is_read_only():
    ctx, sol = solution(1, 5, 0)
    with pytest.raises(ValueError):
        sol.points[1, 0] = 0.0


def test_cannot_act_on_two_points():
    """Update and delete need an interior point; n = 2 leaves them nothing to do."""
    for i in range(N_SCEN):
        ctx, sol = solution(i, 2, 0)
        for a in (K1, K3, R1, R3):
            pts, move = apply_heuristic(a, sol, ctx, np.random.default_rng(0))
            assert not move.acted and move.op == "none" and pts is sol.points
            assert not can_act(a, 2, ctx)
        for a in (K2, K4, K5, R2, R4, R5):
            pts, move = apply_heuristic(a, sol, ctx, np.random.default_rng(0))
            assert move.op == "insert" and pts.shape == (3, 3)


def test_insert_cap():
    """Inserts stop at ctx.n_cap control points; K4/K5 then only delete/update."""
    ctx = context(0)
    cap = ctx.n_cap
    assert cap >= ctx.scenario.n_max
    for n in (cap, cap + 3):
        _, sol = solution(0, n, n)
        for a in (K2, R2):
            assert not can_act(a, n, ctx)
            pts, move = check_application(ctx, sol, a, 0)
            assert not move.acted
        for a in (K4, R4):
            for seed in range(20):
                _, move = check_application(ctx, sol, a, seed)
                assert move.op == "delete"
    _, sol = solution(0, cap - 1, 0)
    pts, move = check_application(ctx, sol, K2, 0)
    assert move.op == "insert" and pts.shape[0] == cap


# ----------------------------------------------------------------------------
# threshold operators K6 / R6
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("action", [K6, R6], ids=["K6", "R6"])
@pytest.mark.parametrize(("n_min", "n_max"), [(3, 15), (4, 8), (5, 5), (3, 3), (2, 2), (2, 4)])
def test_threshold(action, n_min, n_max):
    base = scenarios()[5]
    ctx = HeuristicContext(base.with_(n_min=n_min, n_max=n_max))
    for n in range(2, 20):
        P = ue.initial_path(ctx.scenario, n, np.random.default_rng([n, 7919]))
        sol = ctx.solution(P)
        seen = set()
        for seed in range(40):
            pts, move = check_application(ctx, sol, action, seed)
            seen.add(move.op)
            n2 = pts.shape[0]
            if n < n_min:
                assert move.op == "insert" and n2 == n + 1
            elif n > n_max:
                assert move.op == "delete" and n2 == n - 1
            else:
                assert n_min <= n2 <= n_max
        want = threshold_ops(n, ctx) or {"none"}
        assert seen == want, (n, n_min, n_max, seen, want)


def test_threshold_walk_stays_inside():
    """Repeated K6/R6 from inside the band never leave it; from outside they move towards it."""
    ctx = context(5)  # n_min = 4, n_max = 8
    rng = np.random.default_rng(3)
    for start in (2, 3, 4, 6, 8, 9, 14):
        _, sol = solution(5, start, start)
        n_prev = start
        for _ in range(60):
            a = K6 if rng.random() < 0.5 else R6
            pts, _ = apply_heuristic(a, sol, ctx, rng)
            n = pts.shape[0]
            if ctx.n_min <= n_prev <= ctx.n_max:
                assert ctx.n_min <= n <= ctx.n_max
            elif n_prev < ctx.n_min:
                assert n == n_prev + 1
            else:
                assert n == n_prev - 1
            sol, n_prev = ctx.solution(pts), n


# ----------------------------------------------------------------------------
# knowledge-based placement against a naive argmax
# ----------------------------------------------------------------------------


def naive_detail(ctx: HeuristicContext, P: np.ndarray):
    return ue.CostModel(ctx.scenario).evaluate_detailed(np.array(P))


def dist_to_segment_xy(q, a, b) -> float:
    q, a, b = (np.asarray(v, float)[:2] for v in (q, a, b))
    d = b - a
    L2 = float(d @ d)
    t = 0.0 if L2 == 0.0 else min(max(float((q - a) @ d) / L2, 0.0), 1.0)
    return float(np.linalg.norm(q - (a + t * d)))


def placed_between(ctx: HeuristicContext, q, a, b) -> None:
    """Eqs. 18–19: inside the neighbours' bounding box expanded by one cell, and
    (k shared by both axes) within one cell diagonal of the segment a–b."""
    c = ctx.cell
    for ax in (0, 1):
        lo, hi = min(a[ax], b[ax]) - c, max(a[ax], b[ax]) + c
        assert lo - 1e-9 <= q[ax] <= hi + 1e-9, (ax, q, a, b)
    assert dist_to_segment_xy(q, a, b) <= math.sqrt(2.0) * c + 1e-9, (q, a, b)


def test_solution_costs_match_evaluate_detailed():
    for i in range(N_SCEN):
        for n in (2, 3, 4, 5, 8, 13, 20):
            for seed in range(3):
                ctx, sol = solution(i, n, seed)
                d = naive_detail(ctx, sol.points)
                assert sol.segment_cost.shape == (n - 1,)
                assert sol.point_cost.shape == (n,)
                np.testing.assert_allclose(sol.segment_cost, d.segment_cost, rtol=1e-12, atol=1e-12)
                np.testing.assert_allclose(sol.point_cost, d.point_cost, rtol=1e-12, atol=1e-12)
                assert sol.point_cost[0] == 0.0 and sol.point_cost[-1] == 0.0
                assert abs(sol.cost.total - d.cost.total) <= 1e-12
                np.testing.assert_array_equal(sol.cost.raw, d.cost.raw)


@pytest.mark.parametrize("i", range(N_SCEN), ids=lambda i: scenarios()[i].name)
def test_knowledge_based_choices(i):
    """K1 updates / K3 deletes argmax point_cost; K2 inserts into argmax segment_cost.

    Also for the K4–K6 combinations, whatever elementary operator they pick.
    """
    checked = {"update": 0, "insert": 0, "delete": 0}
    for n in range(3, 21):
        for seed in range(2):
            ctx, sol = solution(i, n, 50 * n + seed)
            d = naive_detail(ctx, sol.points)
            j_star = 1 + int(np.argmax(d.point_cost[1:-1]))
            s_star = int(np.argmax(d.segment_cost))
            P = sol.points
            for a in KNOWLEDGE:
                for rs in range(3):
                    pts, move = check_application(ctx, sol, a, rs)
                    if not move.acted:
                        continue
                    checked[move.op] += 1
                    if move.op == "update":
                        assert move.index == j_star, (HEURISTIC_NAMES[a], n)
                        placed_between(ctx, pts[j_star], P[j_star - 1], P[j_star + 1])
                    elif move.op == "insert":
                        assert move.index == s_star + 1, (HEURISTIC_NAMES[a], n)
                        placed_between(ctx, pts[s_star + 1], P[s_star], P[s_star + 1])
                    else:
                        assert move.index == j_star, (HEURISTIC_NAMES[a], n)
                        np.testing.assert_array_equal(pts, np.delete(P, j_star, 0))
    assert min(checked.values()) > 0


def test_k1_offset_is_symmetric_and_k_shared():
    """Neighbours at the same x, y: x* - x_nb = eps_x ~ U(-cell, cell), likewise y."""
    ctx = context(6)  # cell 2.5
    c = ctx.cell
    mid = np.array([ctx.x_max / 2, ctx.y_max / 2])
    s = ctx.scenario
    P = np.array(
        [s.source, [*mid, 40.0], [mid[0] + 7.0, mid[1] - 3.0, 40.0], [*mid, 40.0], s.destination]
    )
    # force the update onto the middle point by making it clearly the worst
    P[2, 2] = float(ctx.terrain.height(*P[2, :2])) - 10.0  # below the ground
    sol = ctx.solution(P)
    assert 1 + int(np.argmax(sol.point_cost[1:-1])) == 2
    rng = np.random.default_rng(0)
    ex, ey = [], []
    for _ in range(3000):
        pts, move = apply_heuristic(K1, sol, ctx, rng)
        assert move.index == 2
        ex.append((pts[2, 0] - mid[0]) / c)
        ey.append((pts[2, 1] - mid[1]) / c)
    for e in (ex, ey):
        assert stats.kstest(e, stats.uniform(loc=-1.0, scale=2.0).cdf).pvalue > P_MIN


def test_new_altitude_uniform_in_band():
    """z - h(x, y) of new points ~ U(d_min, d_max) (no ceiling cap on benchmark A)."""
    ctx, sol = solution(0, 6, 0)
    rng = np.random.default_rng(1)
    for a in (K1, R2):
        dz = []
        for _ in range(2000):
            pts, move = apply_heuristic(a, sol, ctx, rng)
            q = pts[move.index]
            dz.append(q[2] - float(ctx.terrain.height(q[0], q[1])))
        ref = stats.uniform(loc=ctx.d_min, scale=ctx.d_max - ctx.d_min)
        assert stats.kstest(dz, ref.cdf).pvalue > P_MIN, HEURISTIC_NAMES[a]


# ----------------------------------------------------------------------------
# random variants: uniform choices
# ----------------------------------------------------------------------------


def chi2_uniform(values, categories) -> float:
    counts = np.array([sum(v == c for v in values) for c in categories])
    assert counts.sum() == len(values), (set(values), categories)
    return float(stats.chisquare(counts).pvalue)


N_DRAWS = 3000


@pytest.mark.parametrize(
    ("action", "cats"),
    [
        (R1, range(1, 6)),  # n = 7: interior points 1..5
        (R2, range(1, 7)),  # gaps 1..6
        (R3, range(1, 6)),
    ],
    ids=["R1", "R2", "R3"],
)
def test_random_index_uniform(action, cats):
    ctx, sol = solution(2, 7, 3)
    rng = np.random.default_rng(2024)
    idx = [apply_heuristic(action, sol, ctx, rng)[1].index for _ in range(N_DRAWS)]
    assert chi2_uniform(idx, list(cats)) > P_MIN


@pytest.mark.parametrize(
    ("action", "n", "cats"),
    [
        (R4, 7, ("insert", "delete")),
        (R5, 7, ("insert", "delete", "update")),
        (R6, 7, ("insert", "delete", "update")),
        (R6, 15, ("delete", "update")),  # at n_max: no insert
        (R6, 3, ("insert", "update")),  # at n_min: no delete
        (K4, 7, ("insert", "delete")),
        (K5, 7, ("insert", "delete", "update")),
        (K6, 7, ("insert", "delete", "update")),
    ],
    ids=["R4", "R5", "R6", "R6-nmax", "R6-nmin", "K4", "K5", "K6"],
)
def test_operator_choice_uniform(action, n, cats):
    ctx, sol = solution(0, n, 9)
    rng = np.random.default_rng(77)
    ops = [apply_heuristic(action, sol, ctx, rng)[1].op for _ in range(N_DRAWS)]
    assert chi2_uniform(ops, cats) > P_MIN


@pytest.mark.parametrize("action", [R1, R2], ids=["R1", "R2"])
def test_random_point_uniform_over_extent(action):
    ctx, sol = solution(3, 6, 4)
    rng = np.random.default_rng(5)
    xs, ys = [], []
    for _ in range(N_DRAWS):
        pts, move = apply_heuristic(action, sol, ctx, rng)
        xs.append(pts[move.index, 0])
        ys.append(pts[move.index, 1])
    assert stats.kstest(xs, stats.uniform(scale=ctx.x_max).cdf).pvalue > P_MIN
    assert stats.kstest(ys, stats.uniform(scale=ctx.y_max).cdf).pvalue > P_MIN
    assert abs(stats.pearsonr(xs, ys).statistic) < 0.1


def test_can_act_agrees_with_apply():
    for i in (0, 4, 5):
        ctx = context(i)
        for n in [*range(2, 22), ctx.n_cap - 1, ctx.n_cap, ctx.n_cap + 1]:
            _, sol = solution(i, n, n)
            for a in range(N_HEURISTICS):
                acts = {
                    apply_heuristic(a, sol, ctx, np.random.default_rng(s))[1].acted
                    for s in range(4)
                }
                assert acts == {can_act(a, n, ctx)}, (HEURISTIC_NAMES[a], n)


# ----------------------------------------------------------------------------
# the compiled moves against a plain-Python reference with the same draws
# ----------------------------------------------------------------------------


def _new_point(ctx: HeuristicContext, x: float, y: float, rng: np.random.Generator):
    """Clamp to the extent, then the altitude ``h(x, y) + U(d_min, d_max)`` under the ceiling."""
    from uavpath_env.model._kernels import _bilinear1

    x = min(max(x, 0.0), ctx.x_max)
    y = min(max(y, 0.0), ctx.y_max)
    z = _bilinear1(ctx.terrain.heights, ctx.cell, x, y) + rng.uniform(ctx.d_min, ctx.d_max)
    return x, y, min(z, ctx.ceiling)


def between(ctx: HeuristicContext, a, b, rng: np.random.Generator):
    """Eqs. 18–19: ``k ~ U(0, 1)`` shared by both axes, ``eps ~ U(-1, 1)`` cells each."""
    k = rng.random()
    ex, ey = rng.uniform(-1.0, 1.0, 2) * ctx.cell
    return _new_point(ctx, a[0] + k * (b[0] - a[0]) + ex, a[1] + k * (b[1] - a[1]) + ey, rng)


def anywhere(ctx: HeuristicContext, rng: np.random.Generator):
    """A point uniform over the extent."""
    return _new_point(ctx, rng.uniform(0.0, ctx.x_max), rng.uniform(0.0, ctx.y_max), rng)


def reference_apply(action: int, sol, ctx: HeuristicContext, rng: np.random.Generator):
    """The heuristics drawn one number at a time, in plain Python and numpy.

    ``between`` / ``anywhere`` place the new point (Eqs. 18–19), the
    knowledge-based choice is ``np.argmax`` over the solution's segment and
    point costs; the compiled kernel must give the same points bit for bit
    and leave the generator in the same state.
    """
    ops = list(available_ops(action, sol.n, ctx))  # the operator order the draw indexes
    assert set(ops) == expected_ops(action, sol.n, ctx)
    if not ops:
        return sol.points, Move(action, "none", -1)
    op = ops[0] if len(ops) == 1 else ops[int(rng.integers(len(ops)))]
    P = np.array(sol.points)
    n = P.shape[0]
    if op == "insert":
        if action < 6:
            s = int(np.argmax(sol.segment_cost))
            new, at = between(ctx, P[s], P[s + 1], rng), s + 1
        else:
            at = int(rng.integers(1, n))
            new = anywhere(ctx, rng)
        return np.insert(P, at, new, axis=0), Move(action, op, at)
    j = 1 + int(np.argmax(sol.point_cost[1:-1])) if action < 6 else int(rng.integers(1, n - 1))
    if op == "delete":
        return np.delete(P, j, axis=0), Move(action, op, j)
    P[j] = between(ctx, P[j - 1], P[j + 1], rng) if action < 6 else anywhere(ctx, rng)
    return P, Move(action, op, j)


@PROP
@MOVES
def test_compiled_moves_match_python_reference(i, n, action, path_seed, seed):
    ctx, sol = solution(i, n, path_seed)
    r1, r2 = np.random.default_rng(seed), np.random.default_rng(seed)
    p1, m1 = apply_heuristic(action, sol, ctx, r1)
    p2, m2 = reference_apply(action, sol, ctx, r2)
    np.testing.assert_array_equal(p1, p2)
    assert m1 == m2
    assert r1.random() == r2.random()  # the same numbers were drawn


@PROP
@MOVES
def testpropose_evaluate_matches_apply_then_evaluate(i, n, action, path_seed, seed):
    from uavpath_env.model.cost import Cost
    from uavpath_env.search.heuristics import propose_evaluate

    ctx, sol = solution(i, n, path_seed)
    r1, r2 = np.random.default_rng(seed), np.random.default_rng(seed)
    before = ctx.model.n_evaluations
    op, pts, res, pen = propose_evaluate(action, sol, ctx, r1)
    p2, m2 = apply_heuristic(action, sol, ctx, r2)
    assert op == m2.op
    if not m2.acted:
        assert pts is None and ctx.model.n_evaluations == before
        return
    assert ctx.model.n_evaluations == before + 1
    ref = ctx.solution(p2)
    np.testing.assert_array_equal(pts, p2)
    got = Cost._from_row(res)
    np.testing.assert_array_equal(got.raw, ref.cost.raw)
    np.testing.assert_array_equal(got.normalized, ref.cost.normalized)
    assert got.total == ref.cost.total and got.feasible == ref.cost.feasible
    np.testing.assert_array_equal(pen, ref.segment_cost)
    assert r1.random() == r2.random()


@pytest.mark.parametrize("action", range(6, 12), ids=HEURISTIC_NAMES[6:])
def test_random_heuristics_read_only_the_points(action):
    """R1–R6 need no costs: a points-only Solution (as the GA builds) gives the same move."""
    from uavpath_env.search.heuristics import Solution

    for i in range(N_SCEN):
        for n in (2, 3, 6, 12):
            ctx, sol = solution(i, n, 100 + n)
            bare = Solution(sol.points, None, None)  # type: ignore[arg-type]
            p1, m1 = apply_heuristic(action, sol, ctx, np.random.default_rng(n))
            p2, m2 = apply_heuristic(action, bare, ctx, np.random.default_rng(n))
            np.testing.assert_array_equal(p1, p2)
            assert m1 == m2


def test_solution_with_segment_costs_of_another_path_is_refused():
    """A knowledge-based move needs one cost per segment of these points (no silent misread)."""
    from uavpath_env.search.heuristics import Solution, propose_evaluate

    ctx, sol = solution(0, 6, 1)
    for seg in (np.zeros(150), np.zeros(4), np.zeros(6), None):
        bad = Solution(sol.points, sol.cost, seg)  # type: ignore[arg-type]
        for fn in (apply_heuristic, propose_evaluate):
            with pytest.raises(ValueError, match="segment_cost must have shape"):
                fn(K1, bad, ctx, np.random.default_rng(0))
    apply_heuristic(
        R1, Solution(sol.points, sol.cost, np.zeros(150)), ctx, np.random.default_rng(0)
    )  # random moves do not read it
