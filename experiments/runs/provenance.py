"""What a run records about where it came from: package versions (saved in ``run.json``)."""

from __future__ import annotations

import importlib.metadata as md
import platform

__all__ = ["package_versions"]

#: The distributions whose versions every run records.
PACKAGES = (
    "uavpath",
    "numpy",
    "scipy",
    "numba",
    "gymnasium",
    "stable-baselines3",
    "sb3-contrib",
    "torch",
)


def package_versions() -> dict[str, str]:
    """Versions of Python, the platform and the packages a run depends on."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in PACKAGES:
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            out[name] = "not installed"
    return out
