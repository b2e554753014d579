"""Threat zones (paper C4): a sphere, or a vertical cylinder unbounded in height."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from uavpath_env.model.validation import check_choice, check_number, is_sequence

__all__ = ["THREAT_SHAPES", "Threat"]

#: Threat shapes (paper C4).
THREAT_SHAPES = ("sphere", "cylinder")


@dataclass(frozen=True)
class Threat:
    """A threat zone (paper C4).

    Parameters
    ----------
    centre : (x, y, z)
        Metres.  For a cylinder only ``x, y`` matter.
    radius : float
        Metres, > 0.
    shape : {"sphere", "cylinder"}
        A sphere, or a vertical cylinder unbounded in height (a no-fly zone).
    """

    centre: tuple[float, float, float]
    radius: float
    shape: str = "sphere"

    def __post_init__(self) -> None:
        """Validate and normalise the fields (centre as three floats)."""
        try:
            c = (
                np.array(self.centre, dtype=np.float64).reshape(-1)
                if is_sequence(self.centre)
                else None
            )
        except (TypeError, ValueError):
            c = None
        if c is not None and c.shape == (2,):
            c = np.append(c, 0.0)
        if c is None or c.shape != (3,) or not np.isfinite(c).all():
            raise ValueError(f"threat centre must be finite (x, y, z), got {self.centre!r}")
        object.__setattr__(self, "centre", tuple(float(v) for v in c))
        r = check_number(self.radius, "threat radius", low=0.0, strict=True)
        object.__setattr__(self, "radius", r)
        check_choice(self.shape, "threat shape", THREAT_SHAPES)

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping for scenario files."""
        return {"centre": list(self.centre), "radius": self.radius, "shape": self.shape}
