"""The files of a training run directory (see :mod:`experiments.runs.training`).

What :func:`experiments.runs.training.train` and its callbacks
(:mod:`experiments.runs.callbacks`) write and read in a run directory: its default
name, the model bundles (``model.zip`` and ``vecnormalize.pkl``, never with
non-finite weights), ``checkpoints/state.json`` (step count and best
validation score), the latest checkpoint, and ``run.json`` (command line,
package versions, start and end, one entry per resume).  Each file is written
atomically, one at a time.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from experiments.runs.provenance import package_versions
from uavpath_env.model.atomic import atomic_save, atomic_write_text

if TYPE_CHECKING:
    from experiments.runs.train_config import TrainConfig

__all__ = [
    "Diverged",
    "best_so_far",
    "finish_meta",
    "finite_weights",
    "json_number",
    "new_run_dir",
    "read_json",
    "save_bundle",
    "save_checkpoint",
    "start_meta",
    "write_state",
]


def new_run_dir(cfg: TrainConfig) -> Path:
    """``cfg.run_dir``, or ``runs/UAVPath-v0_<algo>_seed<seed>_<timestamp>``."""
    if cfg.run_dir:
        return Path(cfg.run_dir)
    algo = "maskppo" if cfg.masks else "ppo"
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"UAVPath-v0_{algo}_seed{cfg.seed}_{stamp}"


def finite_weights(model: Any) -> bool:
    """Whether every weight of the policy (and the observation statistics) is finite."""
    import torch

    if not all(bool(torch.isfinite(t).all()) for t in model.policy.state_dict().values()):
        return False
    rms = getattr(model.get_env(), "obs_rms", None)
    if rms is not None and not (np.isfinite(rms.mean).all() and np.isfinite(rms.var).all()):
        return False
    return True


class Diverged(ValueError):
    """Training produced non-finite weights; nothing was written over the checkpoint."""


def save_bundle(model: Any, venv: Any, folder: Path, normalize: bool) -> None:
    """Write ``model.zip`` (and ``vecnormalize.pkl``) into ``folder``; :class:`Diverged` if NaN."""
    if not finite_weights(model):
        raise Diverged(f"non-finite weights at step {model.num_timesteps}; {folder} not written")
    atomic_save(folder / "model.zip", model.save)
    if normalize:
        atomic_save(folder / "vecnormalize.pkl", venv.save)


def json_number(x: float) -> float | None:
    """``x`` for JSON: ``None`` (null) for inf or NaN, which JSON cannot hold."""
    return float(x) if x is not None and math.isfinite(x) else None


def read_json(path: Path) -> dict[str, Any]:
    """The JSON object in ``path``, or ``{}`` where it is missing, unreadable or not an object."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def best_so_far(run_dir: Path) -> float:
    """The validation score of ``best/`` (``best/validation.json``, else state.json), or inf."""
    for path, key in (
        (run_dir / "best" / "validation.json", "mean_best_cost"),
        (run_dir / "checkpoints" / "state.json", "best_validation"),
    ):
        v = read_json(path).get(key)
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            return float(v)
    return math.inf


def write_state(run_dir: Path, timesteps: int, best: float) -> None:
    """Write ``checkpoints/state.json``: the checkpoint's step count and best validation score."""
    atomic_write_text(
        run_dir / "checkpoints" / "state.json",
        json.dumps(
            {
                "timesteps": int(timesteps),
                "best_validation": json_number(best),
                "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
            },
            indent=2,
        ),
    )


def save_checkpoint(
    model: Any, run_dir: Path, cfg: TrainConfig, best: float, timesteps: int | None = None
) -> None:
    """Write the latest checkpoint (model, statistics, state.json) atomically.

    ``timesteps`` (default the model's count) is the step count saved with it.
    Non-finite weights raise ``ValueError`` and write nothing.
    """
    ck = run_dir / "checkpoints"
    saved = int(model.num_timesteps)
    if timesteps is not None:
        model.num_timesteps = int(timesteps)
    try:
        save_bundle(model, model.get_env(), ck, cfg.normalize)
    finally:
        model.num_timesteps = saved
    write_state(run_dir, model.num_timesteps if timesteps is None else timesteps, best)


def start_meta(
    run_dir: Path, cfg: TrainConfig, command: list[str], resumed: bool, from_timesteps: int
) -> dict[str, Any]:
    """Write ``run.json`` at the start of a run or a resume; the mapping written.

    A resume of a run whose ``run.json`` records a command keeps it and
    appends an entry to ``resumes`` (command, start, step count it resumes
    from, package versions), dropping the previous end fields; otherwise a
    new record (seed, command, versions, start) is written.
    """
    now = time.strftime("%Y-%m-%dT%H:%M:%S")
    old_meta = read_json(run_dir / "run.json") if resumed else {}
    if old_meta.get("command") is not None:
        meta = old_meta
        meta["resumed"] = True
        meta.setdefault("resumes", []).append(
            {
                "command": command,
                "started": now,
                "from_timesteps": int(from_timesteps),
                "versions": package_versions(),
            }
        )
        for key in ("finished", "interrupted", "wall_seconds"):
            meta.pop(key, None)
    else:
        meta = {
            "seed": cfg.seed,
            "command": command,
            "versions": package_versions(),
            "started": now,
            "resumed": resumed,
            "resumes": [],
        }
    atomic_write_text(run_dir / "run.json", json.dumps(meta, indent=2))
    return meta


def finish_meta(
    run_dir: Path, meta: dict[str, Any], timesteps: int, interrupted: bool, t0: float
) -> None:
    """Write ``run.json`` at the end of a run: end time, steps counted, interrupted, wall time."""
    meta.update(
        {
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "timesteps": timesteps,
            "interrupted": interrupted,
            "wall_seconds": time.time() - t0,
        }
    )
    atomic_write_text(run_dir / "run.json", json.dumps(meta, indent=2))
