"""Agents by name: ``"SCF-IE"``, ``"GR-OI"``, ``"FIXED-K1"``, ``"FIXED-R6-AM"``, ...

A name is ``<selector>-<acceptance>`` (case-insensitive) with a selector of
:data:`SELECTOR_NAMES` and an acceptance of :data:`ACCEPTANCE_PLUS` (the
paper's AM, OI, IE and simulated annealing SA), or ``FIXED-<heuristic>`` with
an optional ``-<acceptance>`` (IE by default), or one of the GAs
:data:`agents.solver.GA_AGENTS` (``"GA"``, ``"REF-GA"``), or one of the
black-box optimizers :data:`agents.blackbox.BLACKBOX_AGENTS` (``"CMA-ES"``,
``"DE"``), or ``"REFINE"`` (:class:`agents.refine.RefineOnly`: always the
refinement move of ``UAVPathWide-v0``; ``"REFINE-random"`` from the random start).

Groups: :data:`CLASSIC_AGENTS` (the paper's 21, Table 4 order),
:data:`CLASSIC_PLUS_AGENTS` (the seven selectors with SA), :data:`FIXED_AGENTS`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.base import ACCEPTANCE, HEURISTIC_NAMES, Selector
from agents.blackbox import BLACKBOX_AGENTS, BlackBoxSolver
from agents.classic import SELECTORS, FixedHeuristic
from agents.solver import GA_AGENTS, GeneticSolver
from uavpath_env.rules import ACCEPTANCE_PLUS

__all__ = [
    "ACCEPTANCE",
    "ACCEPTANCE_PLUS",
    "BLACKBOX_AGENTS",
    "CLASSIC_AGENTS",
    "CLASSIC_PLUS_AGENTS",
    "FIXED_AGENTS",
    "GA_AGENTS",
    "SELECTOR_NAMES",
    "make_agent",
    "parse_agent_name",
]

#: The seven selection mechanisms, in the paper's order.
SELECTOR_NAMES: tuple[str, ...] = tuple(SELECTORS)
#: Acceptance criteria in the paper's Table 4 order.
_TABLE4_ACCEPTANCE = ("OI", "AM", "IE")
#: The 21 hyper-heuristics in the paper's Table 4 order (SR-OI, SR-AM, SR-IE, RD-OI, ...).
CLASSIC_AGENTS: tuple[str, ...] = tuple(
    f"{s}-{a}" for s in SELECTOR_NAMES for a in _TABLE4_ACCEPTANCE
)
#: The "classic+" agents (issue 12): the seven selectors with SA acceptance, SR-SA ... OCF-SA.
CLASSIC_PLUS_AGENTS: tuple[str, ...] = tuple(f"{s}-SA" for s in SELECTOR_NAMES)
#: The twelve fixed-heuristic baselines (IE acceptance), in action order.
FIXED_AGENTS: tuple[str, ...] = tuple(f"FIXED-{h}" for h in HEURISTIC_NAMES)


def _valid_message() -> str:
    return (
        f"valid selectors: {list(SELECTOR_NAMES)} or FIXED-<heuristic> with heuristic in "
        f"{list(HEURISTIC_NAMES)}; valid acceptances: {list(ACCEPTANCE_PLUS)} "
        "(e.g. 'SCF-IE', 'GR-OI', 'OCF-SA', 'FIXED-K1', 'FIXED-R6-AM'); or the solvers "
        f"{list(GA_AGENTS) + list(BLACKBOX_AGENTS)}"
    )


def parse_agent_name(name: str) -> tuple[str, str]:
    """Split an agent name into ``(selector, acceptance)``, both upper case.

    ``"scf-ie"`` gives ``("SCF", "IE")``; ``"FIXED-K1"`` gives
    ``("FIXED-K1", "IE")``.

    Raises
    ------
    ValueError
        For an unknown selector or acceptance, with the valid ones listed.
    """
    if not isinstance(name, str):
        raise ValueError(
            f"agent name must be a string, got {type(name).__name__}; " + _valid_message()
        )
    parts = name.strip().upper().split("-")
    if parts[0] == "FIXED":
        if len(parts) not in (2, 3) or parts[1] not in HEURISTIC_NAMES:
            raise ValueError(f"unknown fixed agent {name!r}; " + _valid_message())
        acceptance = parts[2] if len(parts) == 3 else "IE"
        if acceptance not in ACCEPTANCE_PLUS:
            raise ValueError(f"unknown acceptance {parts[2]!r} in {name!r}; " + _valid_message())
        return f"FIXED-{parts[1]}", acceptance
    if parts[0] not in SELECTORS:
        raise ValueError(f"unknown selector {parts[0]!r} in {name!r}; " + _valid_message())
    if len(parts) != 2 or parts[1] not in ACCEPTANCE_PLUS:
        got = "-".join(parts[1:]) or "(none)"
        raise ValueError(f"unknown acceptance {got!r} in {name!r}; " + _valid_message())
    return parts[0], parts[1]


def make_agent(
    name: str, *, rng: np.random.Generator | None = None, env: Any = None, **params: Any
) -> Any:
    """Build an agent from its name: a :class:`Selector`, GA or black-box solver.

    The solvers are :class:`GeneticSolver` and :class:`agents.blackbox.BlackBoxSolver`.

    :param name: e.g. ``"SCF-IE"``, ``"OCF-SA"`` (see :func:`parse_agent_name`),
        ``"GA"`` or ``"REF-GA"`` (then ``params`` are GA configuration fields),
        ``"CMA-ES"`` or ``"DE"`` (then ``params`` are the optimizer's settings).
    :param rng: the agent's generator (``None``: a fixed default, see
        :class:`agents.base.Selector`); :meth:`Selector.reset` replaces it.
    :param env: if given, the agent is bound to it (:meth:`Selector.bind`).
    :param params: selector parameters, e.g. ``alpha``, ``delta`` or
        ``proportion`` for the choice-function selectors.
    """
    if isinstance(name, str) and name.strip().upper() in GA_AGENTS:
        return GeneticSolver(name.strip().upper(), **params)
    if isinstance(name, str) and name.strip().upper() in BLACKBOX_AGENTS:
        return BlackBoxSolver(name.strip().upper(), **params)
    if isinstance(name, str) and name.strip().upper() in ("REFINE", "REFINE-RANDOM"):
        from agents.refine import RefineOnly

        start = "random" if name.strip().upper().endswith("RANDOM") else "line"
        return RefineOnly(start, rng=rng, **params)
    selector, acceptance = parse_agent_name(name)
    # Selector validates against the paper's three; SA (not one of them) is set after.
    built = acceptance if acceptance in ACCEPTANCE else "IE"
    if selector.startswith("FIXED-"):
        agent: Selector = FixedHeuristic(selector.split("-", 1)[1], built, rng=rng, **params)
    else:
        agent = SELECTORS[selector](built, rng=rng, **params)
    agent.acceptance = acceptance
    if env is not None:
        agent.bind(env)
    return agent
