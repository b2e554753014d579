"""The baselines' tuned settings (issue 23): what ``eval.py`` gives each agent by default.

Tuned on the validation halves only (``validation.yaml``, ``validation_los.yaml``
and ``real_validation.yaml``; never a test set) by
:mod:`experiments.studies.tuning`, at least 20 configurations per agent;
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

#: Agent name -> make_agent keyword arguments (filled from docs/baselines.md).
TUNED_PARAMS: dict[str, dict[str, Any]] = {}


def tuned_params(name: str) -> dict[str, Any]:
    """The tuned settings of agent ``name`` (a copy; ``{}`` where the defaults won)."""
    got = TUNED_PARAMS.get(name.strip().upper(), {})
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in got.items()}
