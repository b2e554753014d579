"""The flown-check certificate of SPEC §4: whether a path is safe all along its curve.

:meth:`uavpath_env.CostModel.flown_check` samples the curve by the
constraint-sample rule at an eighth of the scenario's ``resolution``
(:mod:`uavpath_env.model._csamples`) and returns a :class:`FlownCheck`: the least
margins over those samples and ``certified``.  Between two of its samples the
curve is never more than ``r / 2`` from one of them (``r`` the achieved
spacing), so a distance moves by at most ``r / 2`` and the height above the
ground by at most ``(1 + G) r / 2`` (``G`` the local slope bound).  Hence a
certified path keeps every constraint everywhere along the curve; a path
can be feasible in the model and still not be certified (it grazes a
constraint between constraint samples).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uavpath_env.model import _csamples

__all__ = ["FlownCheck", "MARGIN_NAMES"]

#: The margins of the flown check, in the order of its kernel's argmin locations.
MARGIN_NAMES = (
    "min_clearance_margin",
    "min_node_gap",
    "min_floor_margin",
    "min_band_margin",
    "min_threat_margin",
    "min_height",
)
#: What each margin's failure means, for one-line messages.
_WHAT = {
    "min_clearance_margin": "clearance (C2: closer than d_min to a terrain node)",
    "min_node_gap": "collision (C1: below a terrain node)",
    "min_floor_margin": "clearance (C2: less than d_min above the ground)",
    "min_band_margin": "clearance (C2: more than d_max above the ground)",
    "min_threat_margin": "threat (C4: inside a threat zone)",
    "min_height": "collision (C1: under the ground)",
}


def _finite_or_none(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


@dataclass(frozen=True)
class FlownCheck:
    """The flown check of one path (SPEC §4).

    Attributes
    ----------
    certified : bool
        Every margin below at least its requirement, ``f3 = 0`` on the model
        samples and no sampling cap reached: the path keeps C1–C4 everywhere
        along the curve.
    min_clearance_margin : float
        ``min_i min_q s_iq - d_min`` over every grid node ``q`` a point within
        ``r / 2`` of a sample can test (metres; needs ``>= r / 2``).
    min_node_gap : float
        ``min_i min_q (z_i - heights[q])`` over the same nodes (metres;
        needs ``>= r / 2``, so no signed distance can flip sign).
    min_floor_margin : float
        ``min_i d_i - d_min`` (metres; needs ``>= (1 + G) r / 2``).
    min_band_margin : float
        ``min_i d_max - d_i`` (metres; needs ``>= (1 + G) r / 2``).
    min_threat_margin : float
        ``min_i (dist_i - R)`` over the threats (metres; ``+inf`` without
        threats; needs ``>= r / 2``).
    min_height : float
        ``min_i d_i``, the lowest height above the ground (metres; needs
        ``>= (1 + G) r / 2``).
    length : float
        The polyline through the check's samples, metres.
    resolution : float
        ``r``: the achieved spacing, ``max_i du S_i / k_i``, metres.
    slope : float
        ``G``: the largest gradient bound of the cells holding a sample and
        their eight neighbours (metres per metre).
    samples : int
        How many samples the check took.
    capped : bool
        A model interval reached the cap ``K = 8192`` (then not certified).
    curvature : float
        f3 on the model samples (the cost's; must be 0).
    where : dict
        ``margin name -> (x, y, z)``: the sample where each margin is least.
    where_u : dict
        ``margin name -> u``: that sample's curve parameter.
    """

    certified: bool
    min_clearance_margin: float
    min_node_gap: float
    min_floor_margin: float
    min_band_margin: float
    min_threat_margin: float
    min_height: float
    length: float
    resolution: float
    slope: float
    samples: int
    capped: bool
    curvature: float
    where: dict[str, tuple[float, float, float]] = field(default_factory=dict, compare=False)
    where_u: dict[str, float] = field(default_factory=dict, compare=False)

    @classmethod
    def from_row(cls, out: np.ndarray) -> FlownCheck:
        """The record of a :func:`uavpath_env.model._csamples.flown_check` output row."""
        f = dict(zip(_csamples.FLOWN_FIELDS, out[: _csamples.FLOWN_AT].tolist()))
        at = out[_csamples.FLOWN_AT :].reshape(_csamples.FLOWN_N_MARGINS, 4)
        seen = [(q, name) for q, name in enumerate(MARGIN_NAMES) if math.isfinite(f[name])]
        where = {name: (float(at[q, 0]), float(at[q, 1]), float(at[q, 2])) for q, name in seen}
        where_u = {name: float(at[q, 3]) for q, name in seen}
        return cls(
            certified=f["certified"] != 0.0,
            min_clearance_margin=f["min_clearance_margin"],
            min_node_gap=f["min_node_gap"],
            min_floor_margin=f["min_floor_margin"],
            min_band_margin=f["min_band_margin"],
            min_threat_margin=f["min_threat_margin"],
            min_height=f["min_height"],
            length=f["length"],
            resolution=f["resolution"],
            slope=f["slope"],
            samples=int(f["samples"]),
            capped=f["capped"] != 0.0,
            curvature=f["curvature"],
            where=where,
            where_u=where_u,
        )

    # ---------------------------------------------------------- requirements
    def required(self, name: str) -> float:
        """The least value margin ``name`` must reach for the certificate, metres."""
        half = 0.5 * self.resolution
        if name in ("min_floor_margin", "min_band_margin", "min_height"):
            return (1.0 + self.slope) * half
        if name in MARGIN_NAMES:
            return half
        raise ValueError(f"unknown margin {name!r}; valid: {list(MARGIN_NAMES)}")

    def failures(self) -> list[dict[str, Any]]:
        """The tests the path fails, worst first (by shortfall, metres).

        Each entry: ``constraint`` (the margin's name, or ``"curvature"`` /
        ``"cap"``), ``text`` (what it means), ``margin`` and ``required``
        (metres), ``shortfall`` (their difference), ``at`` (the sample's
        ``(x, y, z)``, metres, or ``None``) and ``u`` (its curve parameter,
        or ``None``).
        """
        out: list[dict[str, Any]] = []
        for name in MARGIN_NAMES:
            v = getattr(self, name)
            need = self.required(name)
            if v < need:
                out.append(
                    {
                        "constraint": name,
                        "text": _WHAT[name],
                        "margin": v,
                        "required": need,
                        "shortfall": need - v,
                        "at": self.where.get(name),
                        "u": self.where_u.get(name),
                    }
                )
        out.sort(key=lambda e: -e["shortfall"])
        if self.curvature > 0.0:
            out.append(
                {
                    "constraint": "curvature",
                    "text": "curvature (C3: an angle below theta_min)",
                    "margin": -self.curvature,
                    "required": 0.0,
                    "shortfall": self.curvature,
                    "at": None,
                    "u": None,
                }
            )
        if self.capped:
            out.append(
                {
                    "constraint": "cap",
                    "text": "sampling cap reached (control points too far apart to check)",
                    "margin": 0.0,
                    "required": 0.0,
                    "shortfall": 0.0,
                    "at": None,
                    "u": None,
                }
            )
        return out

    @property
    def lowest_clearance(self) -> float:
        """The least height above ``d_min``: of the ground below and of the nearby nodes, metres."""
        return min(self.min_clearance_margin, self.min_floor_margin)

    def describe(self) -> str:
        """One line: ``certified at 0.62 m: lowest clearance 37 m above d_min, ...``."""
        thr = (
            f"nearest threat {self.min_threat_margin:.3g} m"
            if math.isfinite(self.min_threat_margin)
            else "no threats"
        )
        head = (
            f"{'certified' if self.certified else 'NOT certified'} at "
            f"{self.resolution:.3g} m: lowest clearance {self.lowest_clearance:.3g} m "
            f"above d_min, {self.min_band_margin:.3g} m under d_max, {thr}"
        )
        if self.certified:
            return head
        worst = self.failures()[0]
        at = worst["at"]
        where = "" if at is None else f" at ({at[0]:.1f}, {at[1]:.1f}, {at[2]:.1f}) m"
        return (
            f"{head}; fails {worst['text']}{where}: margin {worst['margin']:.3g} m, "
            f"needs {worst['required']:.3g} m"
        )

    def to_dict(self) -> dict[str, Any]:
        """The whole certificate as a JSON-safe mapping (``None`` for an infinite margin)."""
        d: dict[str, Any] = {"certified": self.certified}
        for name in MARGIN_NAMES:
            d[name] = _finite_or_none(getattr(self, name))
        d.update(
            length=self.length,
            resolution=self.resolution,
            slope=self.slope,
            samples=self.samples,
            capped=self.capped,
            curvature=self.curvature,
            required={name: self.required(name) for name in MARGIN_NAMES},
            where={k: list(v) for k, v in self.where.items()},
            where_u=dict(self.where_u),
            failures=[
                {k: (list(v) if isinstance(v, tuple) else v) for k, v in e.items()}
                for e in self.failures()
            ],
            summary=self.describe(),
        )
        return d
