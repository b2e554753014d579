"""The baselines' tuned settings (issue 23): what ``eval.py`` gives each agent by default.

Tuned on the validation halves only (``validation.yaml``, ``validation_los.yaml``
and ``real_validation.yaml``; never a test set) by
:mod:`experiments.studies.tuning`, 32 configurations per agent;
the search, its scores and why each winner won are in ``docs/baselines.md``.

:data:`TUNED_PARAMS` maps an agent name (upper case) to the keyword
arguments of :func:`agents.make_agent` (``env_options`` for the selectors'
env settings).  :class:`experiments.runs.evaluation.EvalConfig` applies them
(``tuned=True``, the default) under the agents' own names; an explicit
``agent_params`` entry is laid over them.  :func:`agents.make_agent` itself
keeps each agent's code defaults (the paper's settings for ``GA`` and
``REF-GA``), so the paper's designs and tables stay the paper's.
"""

from __future__ import annotations

from typing import Any

__all__ = ["TUNED_PARAMS", "tuned_params"]

#: Agent name -> make_agent keyword arguments: the winners of
#: ``python tools/tune_baselines.py --seeds 3`` (``reports/tuning/tuned.json``;
#: docs/baselines.md has every configuration's score).  The seven SA
#: selectors share one setting (tuned as one family).
TUNED_PARAMS: dict[str, dict[str, Any]] = {
    "CMA-ES": {"sigma0": 0.03, "popsize": 16},
    "DE": {
        "strategy": "best1bin",
        "popsize": 2,
        "mutation": 0.5,
        "recombination": 0.9,
        "init": "sobol",
    },
    "REFINE": {"intensity": 1, "sigma0": 0.03, "popsize": 16},
    "GR-AM": {"env_options": {"search_margins": False, "feasible_start": False}},
    "SR-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "RD-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "RPD-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "GR-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "SCF-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "RCF-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "OCF-SA": {"env_options": {"sa_accept0": 0.5, "sa_end_ratio": 0.0001}},
    "GA": {"population": 200, "mutation_rate": 0.3, "crossover_rate": 0.9},
    "REF-GA": {
        "population": 100,
        "truncation": 0.3,
        "nonuniform_mutation": 0.3,
        "heuristic_crossover": 0.5,
    },
}


def tuned_params(name: str) -> dict[str, Any]:
    """The tuned settings of agent ``name`` (a copy; ``{}`` where the defaults won)."""
    got = TUNED_PARAMS.get(name.strip().upper(), {})
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in got.items()}
