"""Ray Tune searches over PPO configs and seeds: ``train.py sweep=FILE.yaml [key=value ...]``.

A sweep file (YAML, the fields of :class:`SweepConfig`)::

    out: runs/sweep-lr            # the sweep folder (default runs/sweep-<file stem>)
    num_samples: 4                # draws of the random parameters (x every grid value)
    search_seed: 0                # seeds the draws: the same file gives the same trials
    base:                         # TrainConfig fields every trial shares
      total_timesteps: 40000
      eval_freq: 4000             # the validation ASHA decides on (also the default rung)
      n_envs: 2
    space:                        # dotted TrainConfig fields -> a distribution
      ppo.learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
      ppo.ent_coef: {uniform: [0.0, 0.02]}
      ppo.n_steps: {choice: [128, 256]}
      seed: {grid: [0, 1, 2]}     # grid: every value, for every draw
    asha: {grace_period: 0, reduction_factor: 2, brackets: 1}

Distributions: ``choice``, ``grid`` (lists), ``uniform``, ``loguniform``
(``[low, high]``), ``randint`` (``[low, high)``), ``qrandint`` /
``quniform`` (``[low, high, q]``), or a plain value (fixed).

Every trial is an ordinary :func:`experiments.runs.training.train` run in
``OUT/trials/<trial id>/`` (model, VecNormalize, config.yaml, run.json,
best/, checkpoints/, evaluations.csv).  It reports each validation (the mean
final best cost on the validation set, lower is better) to Tune through
``train``'s ``on_validation`` hook, and an ASHA scheduler (``time_attr``:
timesteps) stops poor trials early; a stopped trial's directory keeps its
latest checkpoint and ``best/`` (``train.py --resume`` can continue it).

Resume: running the same command again (same ``out``) restores the Tune
experiment in ``OUT/tune/``: finished trials are kept, unfinished and failed
ones continue from their own run directory's checkpoint.

At the end the sweep writes ``OUT/summary.csv`` and ``OUT/summary.md`` (one
row per trial: status, the sampled parameters, best and last validation
score, steps, run directory; best first) and ``OUT/best_config.yaml``, the
best trial's full TrainConfig, which ``train.py --config`` takes as it is.

``ray_address``: ``""`` starts a local Ray instance for the sweep (all
cores), ``"auto"`` joins a running cluster (``ray start --head``); on a
cluster ``out`` must be on a filesystem every node sees.
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from experiments.cluster.ray_backend import ray_session, require_ray
from experiments.runs.config import from_mapping, load_config, merge_mappings, to_mapping
from experiments.runs.training import TrainConfig, train
from uavpath_env.model.atomic import atomic_write_text

__all__ = ["ASHAConfig", "SweepConfig", "SweepResult", "run_sweep", "search_space", "sweep_main"]

METRIC = "mean_best_cost"
_DISTRIBUTIONS = ("choice", "grid", "uniform", "loguniform", "randint", "qrandint", "quniform")


@dataclass
class ASHAConfig:
    """The ASHA scheduler (``ray.tune.schedulers.ASHAScheduler``), in environment steps.

    :param grace_period: steps before a trial can be stopped (0: ``base.eval_freq``).
    :param reduction_factor: keep the best 1/``reduction_factor`` at each rung.
    :param brackets: ASHA brackets.
    """

    grace_period: int = 0
    reduction_factor: int = 2
    brackets: int = 1

    def __post_init__(self) -> None:
        """Check the values."""
        if self.grace_period < 0:
            raise ValueError(f"asha.grace_period must be >= 0, got {self.grace_period}")
        if self.reduction_factor < 2:
            raise ValueError(f"asha.reduction_factor must be >= 2, got {self.reduction_factor}")
        if self.brackets < 1:
            raise ValueError(f"asha.brackets must be >= 1, got {self.brackets}")


@dataclass
class SweepConfig:
    """A Ray Tune sweep over :class:`experiments.runs.training.TrainConfig` (module docstring).

    :param out: the sweep folder ("" -> ``runs/sweep-<sweep file stem>``).
    :param num_samples: draws of the random parameters (each grid combination each time).
    :param search_seed: seed of those draws.
    :param base: TrainConfig fields shared by every trial.
    :param space: dotted TrainConfig fields -> distribution (or a fixed value).
    :param asha: the scheduler.
    :param max_concurrent: trials at once (0: as many as the CPUs allow).
    :param cpus_per_trial: CPUs a trial reserves.
    :param ray_address: ``""`` a local Ray instance, ``"auto"`` a running cluster.
    """

    out: str = ""
    num_samples: int = 1
    search_seed: int = 0
    base: dict[str, Any] = field(default_factory=dict)
    space: dict[str, Any] = field(default_factory=dict)
    asha: ASHAConfig = field(default_factory=ASHAConfig)
    max_concurrent: int = 0
    cpus_per_trial: float = 1.0
    ray_address: str = ""

    def __post_init__(self) -> None:
        """Check the values (the space and base are checked by :func:`search_space`)."""
        if self.num_samples < 1:
            raise ValueError(f"num_samples must be >= 1, got {self.num_samples}")
        if self.max_concurrent < 0:
            raise ValueError(f"max_concurrent must be >= 0, got {self.max_concurrent}")
        if not self.cpus_per_trial > 0:
            raise ValueError(f"cpus_per_trial must be > 0, got {self.cpus_per_trial}")
        if "run_dir" in self.base or "run_dir" in self.space:
            raise ValueError("base/space: run_dir is set per trial (OUT/trials/<trial id>)")


@dataclass
class SweepResult:
    """What :func:`run_sweep` wrote."""

    out_dir: Path
    summary_csv: Path
    summary_md: Path
    best_config: Path | None
    rows: list[dict[str, Any]]


# ------------------------------------------------------------------ the space
def _nest(flat: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in flat.items():
        node = out
        *head, last = str(key).split(".")
        for part in head:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(f"space: {key} conflicts with another key")
        node[last] = value
    return out


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def _spec(key: str, value: Any) -> tuple[str, Any]:
    """``(kind, args)`` of one space entry, checked."""
    if not isinstance(value, dict):
        return "fixed", value
    if len(value) != 1 or next(iter(value)) not in _DISTRIBUTIONS:
        raise ValueError(
            f"space.{key}: expected one of {list(_DISTRIBUTIONS)} "
            f"(e.g. {{loguniform: [1.0e-4, 1.0e-3]}}), got {value!r}"
        )
    kind, args = next(iter(value.items()))
    if kind in ("choice", "grid"):
        if not isinstance(args, list) or not args:
            raise ValueError(f"space.{key}: {kind} needs a non-empty list, got {args!r}")
        return kind, args
    want = 3 if kind in ("qrandint", "quniform") else 2
    if (
        not isinstance(args, list)
        or len(args) != want
        or any(isinstance(a, bool) or not isinstance(a, (int, float)) for a in args)
    ):
        raise ValueError(f"space.{key}: {kind} needs {want} numbers, got {args!r}")
    if not args[0] < args[1] or (kind == "loguniform" and args[0] <= 0):
        raise ValueError(
            f"space.{key}: {kind} needs low < high (and low > 0 for loguniform), got {args!r}"
        )
    return kind, args


def _examples(kind: str, args: Any) -> list[Any]:
    """Values of a distribution that every trial's config check should accept."""
    if kind == "fixed":
        return [args]
    if kind in ("choice", "grid"):
        return list(args)
    if kind in ("randint", "qrandint"):
        return [int(args[0]), int(args[1]) - (1 if kind == "randint" else 0)]
    return [args[0], args[1]]


def search_space(cfg: SweepConfig) -> dict[str, Any]:
    """The Tune ``param_space`` of ``cfg.space`` (nested like TrainConfig), checked.

    Every value a distribution can take is checked against TrainConfig with
    ``cfg.base`` (its bounds for continuous ones), so a bad space fails here,
    with one line, before Ray starts.
    """
    from ray import tune

    flat: dict[str, Any] = {}
    for key, value in cfg.space.items():
        kind, args = _spec(key, value)
        for v in _examples(kind, args):
            try:
                from_mapping(TrainConfig, merge_mappings(cfg.base, _nest({key: v})))
            except ValueError as exc:
                raise ValueError(f"space.{key}={v!r}: {exc}") from exc
        flat[key] = {
            "fixed": lambda a: a,
            "choice": tune.choice,
            "grid": tune.grid_search,
            "uniform": lambda a: tune.uniform(*a),
            "loguniform": lambda a: tune.loguniform(*a),
            "randint": lambda a: tune.randint(*a),
            "qrandint": lambda a: tune.qrandint(*a),
            "quniform": lambda a: tune.quniform(*a),
        }[kind](args)
    try:
        from_mapping(TrainConfig, cfg.base)
    except ValueError as exc:
        raise ValueError(f"base: {exc}") from exc
    return _nest(flat)


# ------------------------------------------------------------------ one trial
def _last_validation(run_dir: Path) -> tuple[int, float] | None:
    path = run_dir / "evaluations.csv"
    if not path.is_file():
        return None
    rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    if not rows:
        return None
    return int(rows[-1]["timesteps"]), float(rows[-1]["mean_best_cost"])


def _trial(config: dict[str, Any]) -> None:
    """The Tune trainable: one ordinary training run, reporting each validation."""
    from ray import tune

    base = config["__base__"]
    sweep_dir = Path(config["__out__"])
    params = {k: v for k, v in config.items() if not k.startswith("__")}
    trial_id = tune.get_context().get_trial_id()
    run_dir = sweep_dir / "trials" / str(trial_id)
    final: list[tuple[int, float]] = []

    def report(t: int, score: float, phase: str) -> None:
        if phase == "final":  # reported once train() has written model.zip (below)
            final.append((t, score))
            return
        tune.report(
            {
                METRIC: score if math.isfinite(score) else 1e9,
                "timesteps": int(t),
                "final": False,
                "run_dir": str(run_dir),
            }
        )

    command = ["train.py", f"sweep={config['__file__']}", f"trial={trial_id}"]
    mapping = merge_mappings(base, params)
    mapping.update(run_dir=str(run_dir), progress=False)
    if (run_dir / "config.yaml").is_file():  # a restored sweep: continue this trial's run
        cfg = load_config(
            TrainConfig,
            run_dir / "config.yaml",
            [f"total_timesteps={mapping.get('total_timesteps', 50_000)}", "progress=false"],
        )
        res = train(cfg, resume=run_dir, command=command, on_validation=report)
    else:
        res = train(from_mapping(TrainConfig, mapping), command=command, on_validation=report)
    if not final:  # finished before (a restored sweep), or no validation: what is known
        last = _last_validation(run_dir)
        final.append(last if last is not None else (res.timesteps, math.inf))
    t, score = final[-1]
    tune.report(
        {
            METRIC: score if math.isfinite(score) else 1e9,
            "timesteps": int(t),
            "final": not res.interrupted,
            "run_dir": str(run_dir),
        }
    )


# ------------------------------------------------------------------ the sweep
def _default_out(sweep_file: str | None) -> Path:
    stem = Path(sweep_file).stem if sweep_file else time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"sweep-{stem}"


def _absolute_paths(base: dict[str, Any], root: Path) -> dict[str, Any]:
    """Scenario files relative to the sweep command's folder (trials run elsewhere)."""
    out = dict(base)
    for key in ("scenarios", "validation"):
        v = out.get(key)
        if isinstance(v, str) and v and v != "none" and not Path(v).is_absolute():
            out[key] = str((root / v).resolve())
    return out


def _summary(out: Path, results: Any, total: int) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for r in results:
        df = r.metrics_dataframe
        params = {k: v for k, v in _flat(r.config or {}).items() if not k.startswith("__")}
        scores = [] if df is None or METRIC not in df else [float(x) for x in df[METRIC]]
        last = r.metrics or {}
        steps = int(last.get("timesteps", 0) or 0)
        if r.error is not None:
            status = "error"
        elif last.get("final"):
            status = "finished"
        elif steps and steps < total:
            status = "stopped early (ASHA)"
        else:
            status = "unfinished"
        run_dir = str(last.get("run_dir", ""))
        rows.append(
            {
                "trial": Path(run_dir).name if run_dir else Path(r.path or "").name,
                **params,
                "best_" + METRIC: min(scores) if scores else math.nan,
                "last_" + METRIC: scores[-1] if scores else math.nan,
                "validations": len(scores),
                "timesteps": steps,
                "status": status,
                "run_dir": run_dir,
            }
        )
    rows.sort(key=lambda r: (math.isnan(r["best_" + METRIC]), r["best_" + METRIC]))
    return rows


def _write_tables(out: Path, rows: list[dict[str, Any]]) -> tuple[Path, Path]:
    cols: list[str] = []
    for r in rows:
        cols.extend(k for k in r if k not in cols)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(out / "summary.csv", buf.getvalue())

    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return "" if math.isnan(v) else f"{v:.6g}"
        return str(v)

    lines = [
        f"# Sweep {out}",
        "",
        f"{len(rows)} trials, best validation score first "
        f"({METRIC}: mean final best cost on the validation set, lower is better).",
        "",
        "| rank | " + " | ".join(cols) + " |",
        "|" + " --- |" * (len(cols) + 1),
    ]
    lines += [
        f"| {i + 1} | " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |"
        for i, r in enumerate(rows)
    ]
    if rows and not math.isnan(rows[0]["best_" + METRIC]):
        lines += [
            "",
            f"Best: trial {rows[0]['trial']} ({METRIC} "
            f"{rows[0]['best_' + METRIC]:.6g}); its config is `best_config.yaml` "
            f"(`python train.py --config {out / 'best_config.yaml'}`), its policy "
            f"`{rows[0]['run_dir']}/best/`.",
        ]
    atomic_write_text(out / "summary.md", "\n".join(lines) + "\n")
    return out / "summary.csv", out / "summary.md"


def run_sweep(cfg: SweepConfig, *, sweep_file: str | None = None) -> SweepResult:
    """Run (or resume) the sweep ``cfg`` and write its summary; see the module docstring."""
    require_ray("train.py sweep=")
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search import BasicVariantGenerator

    base = _absolute_paths(dict(cfg.base), Path.cwd())
    cfg.base = base
    space = search_space(cfg)  # checked before Ray starts or anything is written
    base_cfg = from_mapping(TrainConfig, base)
    out = (Path(cfg.out) if cfg.out else _default_out(sweep_file)).resolve()
    if out.exists() and not out.is_dir():
        raise ValueError(f"out: {out} is a file")
    out.mkdir(parents=True, exist_ok=True)
    cfg.out = str(out)

    atomic_write_text(out / "sweep.yaml", yaml.safe_dump(to_mapping(cfg), sort_keys=False))
    total = int(base_cfg.total_timesteps)
    grace = cfg.asha.grace_period or base_cfg.eval_freq or total
    param_space = {
        **space,
        "__base__": base,
        "__out__": str(out),
        "__file__": str(sweep_file or out / "sweep.yaml"),
    }
    storage, name = out / "tune", "sweep"
    with ray_session(cfg.ray_address):
        trainable = tune.with_resources(_trial, {"cpu": cfg.cpus_per_trial})
        exp = storage / name
        if tune.Tuner.can_restore(str(exp)):
            print(f"resuming the sweep in {exp}", file=sys.stderr)
            tuner = tune.Tuner.restore(
                str(exp),
                trainable,
                resume_unfinished=True,
                resume_errored=True,
                param_space=param_space,
            )
        else:
            # max_t above any trial's last step: ASHA must not stop a trial at its end,
            # before its final validation and model.zip (a run ends at the first rollout
            # boundary >= total_timesteps)
            scheduler = ASHAScheduler(
                time_attr="timesteps",
                max_t=2 * total + 1,
                grace_period=min(grace, total),
                reduction_factor=cfg.asha.reduction_factor,
                brackets=cfg.asha.brackets,
            )
            tuner = tune.Tuner(
                trainable,
                param_space=param_space,
                tune_config=tune.TuneConfig(
                    metric=METRIC,
                    mode="min",
                    scheduler=scheduler,
                    num_samples=cfg.num_samples,
                    max_concurrent_trials=cfg.max_concurrent or None,
                    search_alg=BasicVariantGenerator(random_state=cfg.search_seed),
                ),
                run_config=tune.RunConfig(name=name, storage_path=str(storage), verbose=1),
            )
        grid = tuner.fit()
        results = [grid[i] for i in range(len(grid))]
    rows = _summary(out, results, total)
    csv_path, md_path = _write_tables(out, rows)
    best_path = None
    if rows and rows[0]["run_dir"] and (Path(rows[0]["run_dir"]) / "config.yaml").is_file():
        best = yaml.safe_load((Path(rows[0]["run_dir"]) / "config.yaml").read_text())
        best.pop("run_dir", None)
        best["progress"] = True
        best_path = out / "best_config.yaml"
        atomic_write_text(best_path, yaml.safe_dump(best, sort_keys=False))
    atomic_write_text(
        out / "sweep.json",
        json.dumps(
            {
                "trials": len(rows),
                "best": rows[0] if rows else None,
                "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            },
            indent=2,
            default=str,
        ),
    )
    return SweepResult(out, csv_path, md_path, best_path, rows)


def sweep_main(argv: list[str]) -> int:
    """``train.py sweep=FILE.yaml [key=value ...]``: the overrides are SweepConfig fields."""
    files = [a.split("=", 1)[1] for a in argv if a.startswith("sweep=")]
    if len(files) != 1 or not files[0]:
        raise ValueError("sweep=FILE.yaml: give one sweep file")
    rest = [a for a in argv if not a.startswith("sweep=")]
    flags = [a for a in rest if a.startswith("-")]
    if flags:
        raise ValueError(
            f"train.py sweep= takes key=value overrides of the sweep file, not {flags[0]}"
        )
    path = Path(files[0])
    if not path.is_file():
        raise ValueError(f"sweep={path}: no such file")

    require_ray("train.py sweep=")
    cfg = load_config(SweepConfig, path, rest)
    res = run_sweep(cfg, sweep_file=str(path))
    best = res.rows[0] if res.rows else None
    if best is not None:
        print(
            f"best: trial {best['trial']} best_{METRIC}={best['best_' + METRIC]:.6g} "
            f"({best['run_dir']})"
        )
    print(f"summary: {res.summary_md}\nbest config: {res.best_config}")
    return 0
