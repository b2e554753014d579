"""Certificate repair: small local moves that turn a model-feasible path into a certified one.

A search that tests the constraints at its constraint samples (SPEC §4)
learns to graze them: a threat passed a few centimetres off, the band's
floor met exactly, a terrain node just outside a sample's 3 x 3 test.  The
flown check (:meth:`uavpath_env.CostModel.flown_check`) then refuses the
path by a small shortfall.  :func:`repair_certificate` removes those
shortfalls one at a time:

1. take the flown check's worst failure, where it is (``x, y, z`` and the
   curve parameter ``u``) and which way is away from it: up, away from the
   terrain node that is too close, down from the band's top, or out of the
   threat (horizontally for a cylinder, radially for a sphere);
2. move the interior control point of largest B-spline weight at ``u`` that
   way by ``(shortfall + margin) / weight`` (at most ``MAX_STEP_CELLS``
   cells), or, when that does not help, one of the next two, at other step
   sizes; or refit the curve with one control point more (:func:`refit`,
   nearly the same curve, more local control) and move its point of
   largest weight there;
3. keep the move when the path stays feasible on the scenario as given and
   the certificate's total shortfall falls (or the path is certified).

The cost of a path is always the scenario's; the repair only moves points.
Every step is deterministic (no random draws), so a repair repeats exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline

from uavpath_env.model.certificate import FlownCheck
from uavpath_env.model.cost import Cost, CostModel
from uavpath_env.model.paths import as_control_points, degree, knot_vector

__all__ = ["MAX_STEP_CELLS", "RepairResult", "refit", "repair_certificate", "shortfall"]

#: The largest move of one control point in one step, in cells.
MAX_STEP_CELLS = 4.0
#: A move aims this fraction of the requirement past it (so the next check has room).
OVERSHOOT = 1.0
#: The step sizes tried, in turn, as multiples of the aimed move.
SCALES = (1.0, 0.5, 2.0, 0.25, 4.0)


@dataclass(frozen=True)
class RepairResult:
    """What :func:`repair_certificate` did.

    Attributes
    ----------
    points : (n, 3) float64 ndarray
        The repaired control points (the input's when nothing was kept).
    cost : Cost
        Their cost on the scenario as given.
    flown : FlownCheck
        Their certificate.
    steps : int
        Moves kept.
    tried : int
        Moves tried (each one evaluation and one flown check).
    inserted : int
        Control points inserted.
    """

    points: np.ndarray
    cost: Cost
    flown: FlownCheck
    steps: int
    tried: int
    inserted: int


def shortfall(f: FlownCheck) -> float:
    """Total shortfall of a certificate, metres (0 when certified; a cap counts 1e9)."""
    total = 0.0
    for e in f.failures():
        if e["constraint"] == "cap":
            total += 1e9
        else:
            total += float(e["shortfall"])
    return total


def _weights(n: int, u: float) -> np.ndarray:
    """The B-spline basis values ``N_j(u)`` of the ``n`` control points, ``(n,)``."""
    t = np.asarray(knot_vector(n))
    k = degree(n)
    uu = min(max(u, 0.0), 1.0 - 1e-12)
    return np.asarray(BSpline.design_matrix([uu], t, k).toarray()[0])


def _away(model: CostModel, failure: dict, P: np.ndarray) -> np.ndarray:
    """Unit direction (3,) that moves the failing sample away from what it fails."""
    s = model.scenario
    name = failure["constraint"]
    x, y, z = failure["at"]
    if name == "min_band_margin":
        return np.array([0.0, 0.0, -1.0])
    if name == "min_threat_margin":
        best, d = math.inf, np.array([0.0, 0.0, 1.0])
        for th in s.threats:
            c = np.asarray(th.centre, dtype=float)
            v = np.array([x - c[0], y - c[1], 0.0 if th.shape == "cylinder" else z - c[2]])
            dist = float(np.linalg.norm(v)) - th.radius
            if dist < best:
                best = dist
                nv = float(np.linalg.norm(v))
                d = v / nv if nv > 0 else np.array([1.0, 0.0, 0.0])
        return d
    if name == "min_clearance_margin":
        t = s.terrain
        cell = t.cell_size
        w = 1.5 + failure.get("reach", 0.0)
        a0, a1 = max(0, math.ceil(x / cell - w)), min(t.nx - 1, math.floor(x / cell + w))
        b0, b1 = max(0, math.ceil(y / cell - w)), min(t.ny - 1, math.floor(y / cell + w))
        best, d = math.inf, np.array([0.0, 0.0, 1.0])
        for b in range(b0, b1 + 1):
            for a in range(a0, a1 + 1):
                q = np.array([a * cell, b * cell, t.heights[b, a]])
                v = np.array([x, y, z]) - q
                dist = float(np.linalg.norm(v))
                sd = dist if z >= q[2] else -dist
                if sd < best:
                    best = sd
                    d = v / dist if (z >= q[2] and dist > 0) else np.array([0.0, 0.0, 1.0])
        # lift at least as much as push aside: a node's neighbours are as high
        d = d + np.array([0.0, 0.0, 1.0])
        return d / np.linalg.norm(d)
    return np.array([0.0, 0.0, 1.0])  # floor, height, node gap: up


def _clip(model: CostModel, Q: np.ndarray) -> np.ndarray:
    s = model.scenario
    t = s.terrain
    Q[1:-1, 0] = np.clip(Q[1:-1, 0], 0.0, t.x_max)
    Q[1:-1, 1] = np.clip(Q[1:-1, 1], 0.0, t.y_max)
    Q[1:-1, 2] = np.minimum(Q[1:-1, 2], s.ceiling)
    return Q


def _candidates(
    model: CostModel, P: np.ndarray, failure: dict, amount: float
) -> list[tuple[np.ndarray, bool]]:
    """Moved paths to try, best first: ``(points, inserted a point)``."""
    n = P.shape[0]
    u = float(failure["u"])
    d = _away(model, failure, P)
    cap = MAX_STEP_CELLS * model.scenario.terrain.cell_size
    out: list[tuple[np.ndarray, bool]] = []
    if n > 2:
        w = _weights(n, u)
        order = [j for j in np.argsort(-w[1:-1]) + 1 if w[j] > 1e-3][:3]
        for j in order:
            step = min(amount / w[j], cap)
            Q = P.copy()
            Q[j] += d * step
            out.append((_clip(model, Q), False))
    if n < model.scenario.n_max:
        # more control points: the curve refitted with one more (nearly the same curve),
        # then its point of largest weight at u moved away
        R = refit(P, n + 1)
        w = _weights(n + 1, u)
        j = int(np.argmax(w[1:-1])) + 1
        R[j] += d * min(amount / max(w[j], 1e-3), cap)
        out.append((_clip(model, R), True))
    return out


def refit(P: np.ndarray, n_new: int, samples: int = 400) -> np.ndarray:
    """The ``n_new`` control points whose curve is closest to that of ``P`` (least squares).

    Endpoints kept; the curves compared at ``samples`` parameters evenly
    spaced in ``u`` (both on the uniform clamped knots of SPEC §3).

    Returns
    -------
    (n_new, 3) float64 ndarray
    """
    n = P.shape[0]
    u = np.linspace(0.0, 1.0, samples)
    C = BSpline(np.asarray(knot_vector(n)), P, degree(n))(u)
    A = BSpline.design_matrix(u, np.asarray(knot_vector(n_new)), degree(n_new)).toarray()
    A[-1, :] = 0.0
    A[-1, -1] = 1.0
    rhs = C - np.outer(A[:, 0], P[0]) - np.outer(A[:, -1], P[-1])
    inner, *_ = np.linalg.lstsq(A[:, 1:-1], rhs, rcond=None)
    out = np.empty((n_new, 3))
    out[0], out[-1], out[1:-1] = P[0], P[-1], inner
    return out


def repair_certificate(
    model: CostModel, control_points: np.ndarray, *, max_steps: int = 100
) -> RepairResult:
    """Move a feasible path's control points until it is certified (module docstring).

    Parameters
    ----------
    model : CostModel
        The scenario as given (its cost and flown check decide).
    control_points : (n, 3) array_like
        A path; one that is infeasible on the scenario is returned as it is.
    max_steps : int
        Most moves tried.

    Returns
    -------
    RepairResult
    """
    P = np.array(as_control_points(control_points))
    cost = model.evaluate(P)
    flown = model.flown_check(P)
    steps = tried = inserted = 0
    if flown.certified or not cost.feasible:
        return RepairResult(P, cost, flown, 0, 0, 0)
    score = shortfall(flown)
    while tried < max_steps and not flown.certified:
        fails = [e for e in flown.failures() if e["u"] is not None]
        if not fails:
            break  # curvature or a cap: not a local matter
        e = dict(fails[0])
        e["reach"] = 0.5 * flown.resolution / model.scenario.terrain.cell_size
        amount = float(e["shortfall"]) + OVERSHOOT * float(e["required"])
        kept = False
        for scale in SCALES:
            for Q, ins in _candidates(model, P, e, amount * scale):
                tried += 1
                c = model.evaluate(Q)
                if not c.feasible:
                    continue
                f = model.flown_check(Q)
                sc = shortfall(f)
                if f.certified or sc < score - 1e-12:
                    P, cost, flown, score = Q, c, f, sc
                    steps += 1
                    inserted += int(ins)
                    kept = True
                    break
                if tried >= max_steps:
                    break
            if kept or tried >= max_steps:
                break
        if not kept:
            break
    return RepairResult(P, cost, flown, steps, tried, inserted)
