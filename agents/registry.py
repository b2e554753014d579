"""Agents by name: ``"SCF-IE"``, ``"GR-OI"``, ``"FIXED-K1"``, ``"FIXED-R6-AM"``, ...

A name is ``<selector>-<acceptance>`` (case-insensitive) with a selector of
:data:`SELECTOR_NAMES` and an acceptance of :data:`ACCEPTANCE_PLUS` (the
paper's AM, OI, IE and simulated annealing SA), or ``FIXED-<heuristic>`` with
an optional ``-<acceptance>`` (IE by default), or one of the GAs
:data:`agents.solver.GA_AGENTS` (``"GA"``, ``"REF-GA"``), or one of the
black-box optimizers :data:`agents.blackbox.BLACKBOX_AGENTS` (``"CMA-ES"``,
``"DE"``), or ``"REFINE"`` (:class:`agents.refine.RefineOnly`: always the
refinement move of ``UAVPathWide-v0``; ``"REFINE-random"`` from the random start),
or a trained policy (:class:`agents.ppo.PPOSelector`): ``"PPO"`` (the shipped
policy), ``"PPO-12"`` (the shipped 12-action ``UAVPath-v0`` one) or
``"PPO:<run dir or model.zip>"``.

:func:`make_agent` builds every one of them; :func:`expand_agents` expands
the groups ``eval.py`` takes (``classic``, ``classic+``, ``fixed``, ``ga``,
``blackbox``) and checks every name.

Groups: :data:`CLASSIC_AGENTS` (the paper's 21, Table 4 order),
:data:`CLASSIC_PLUS_AGENTS` (the seven selectors with SA), :data:`FIXED_AGENTS`.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import ACCEPTANCE, HEURISTIC_NAMES, Selector
from agents.blackbox import BLACKBOX_AGENTS, BlackBoxSolver
from agents.classic import SELECTORS, FixedHeuristic
from agents.ppo import SHIPPED_POLICIES, PPOSelector
from agents.refine import RefineOnly
from agents.solver import GA_AGENTS, GeneticSolver
from uavpath_env.envs.wide_env import REFINE_POPSIZE, REFINE_SIGMA0, check_refine_settings
from uavpath_env.model.rules import AUTO_N_MAX_LIMIT
from uavpath_env.model.validation import check_bool, check_int
from uavpath_env.search.acceptance import (
    ACCEPTANCE_PLUS,
    SA_ACCEPT0,
    SA_END_RATIO,
    check_sa_settings,
)

#: Env settings a selector's ``env_options`` may carry (:class:`agents.base.Selector`).
SELECTOR_ENV_OPTIONS = (
    "sa_accept0",
    "sa_end_ratio",
    "refine_sigma0",
    "refine_popsize",
    "feasible_moves",
    "feasible_start",
    "search_margins",
    "n_control_points",
)

__all__ = [
    "ACCEPTANCE",
    "ACCEPTANCE_PLUS",
    "BLACKBOX_AGENTS",
    "CLASSIC_AGENTS",
    "CLASSIC_PLUS_AGENTS",
    "FIXED_AGENTS",
    "GA_AGENTS",
    "LEARNED_PREFIX",
    "REFINE_AGENTS",
    "SELECTOR_ENV_OPTIONS",
    "SELECTOR_NAMES",
    "agent_label",
    "agent_weight",
    "clear_policy_cache",
    "expand_agents",
    "is_learned",
    "agent_weight",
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


#: The refinement-only baselines (:class:`agents.refine.RefineOnly`).
REFINE_AGENTS: tuple[str, ...] = ("REFINE", "REFINE-RANDOM")
#: Every trained policy's name starts so: ``PPO``, ``PPO-12``, ``PPO:<dir>``, ``PPO[<dir>]``.
LEARNED_PREFIX = "PPO"
#: The groups :func:`expand_agents` takes, with what they expand to.
GROUPS: dict[str, tuple[str, ...]] = {
    "classic": CLASSIC_AGENTS,
    "classic+": CLASSIC_PLUS_AGENTS,
    "blackbox": BLACKBOX_AGENTS,
    "fixed": FIXED_AGENTS,
    "ga": GA_AGENTS,
}


def _valid_message() -> str:
    return (
        f"valid selectors: {list(SELECTOR_NAMES)} or FIXED-<heuristic> with heuristic in "
        f"{list(HEURISTIC_NAMES)}; valid acceptances: {list(ACCEPTANCE_PLUS)} "
        "(e.g. 'SCF-IE', 'GR-OI', 'OCF-SA', 'FIXED-K1', 'FIXED-R6-AM'); or the solvers "
        f"{list(GA_AGENTS) + list(BLACKBOX_AGENTS)}; {list(REFINE_AGENTS)}; the trained "
        f"policies {list(SHIPPED_POLICIES)} and 'PPO:<run dir or model.zip>'"
    )


def _policy_spec(name: str) -> str | None:
    """``"PPO"``, ``"PPO-12"`` or ``"PPO:<path>"`` (path as given) for a policy name, else None."""
    up = name.upper()
    if up in SHIPPED_POLICIES:
        return up
    if up.startswith(f"{LEARNED_PREFIX}:"):
        return f"{LEARNED_PREFIX}:" + name.split(":", 1)[1]
    return None


def is_learned(name: str) -> bool:
    """Whether ``name`` (an agent name or its label in results) is a trained policy."""
    return str(name).upper().startswith(LEARNED_PREFIX)


def agent_label(spec: str) -> str:
    """The name an agent gets in results: ``PPO:runs/x`` -> ``PPO[x]``.

    ``PPO:runs/x/best`` (or ``.../best/model.zip``) -> ``PPO[x/best]``; a
    model file of another name is named by its stem: ``PPO:runs/x/m2.zip`` -> ``PPO[m2]``.
    Other names are returned as they are.
    """
    if not spec.upper().startswith(f"{LEARNED_PREFIX}:"):
        return spec
    p = Path(spec.split(":", 1)[1])
    if p.suffix == ".zip":
        p = p.parent if p.name == "model.zip" else p.parent / p.stem
    parts = [p.parent.name, p.name] if p.name in ("best", "checkpoints") else [p.name]
    return f"PPO[{'/'.join(x for x in parts if x)}]"


def clear_policy_cache() -> None:
    """Forget the loaded policies (a policy's files changed on disk)."""
    _policy.cache_clear()


@lru_cache(maxsize=8)
def _policy(spec: str) -> PPOSelector:
    """The loaded policy of ``spec`` (cached: loading torch and the model takes a second)."""
    path = SHIPPED_POLICIES[spec] if spec in SHIPPED_POLICIES else spec.split(":", 1)[1]
    return PPOSelector(path, label=agent_label(spec))


def agent_weight(name: str, budget_mode: str) -> float:
    """Relative cost of one run of agent ``name``, for scheduling long runs first.

    GR looks ahead at all twelve heuristics (12 evaluations an iteration in
    ``budget_mode="iterations"``); a policy pays a network forward pass per step.
    """
    if name.upper().startswith("GR-") and budget_mode == "iterations":
        return 12.0
    if is_learned(name):
        return 5.0
    return 1.0


def expand_agents(names: list[str]) -> list[str]:
    """Expand the groups of :data:`GROUPS` and check every name; duplicates dropped.

    Policies are loaded here (cached), so a missing or broken model fails
    before any run starts.  Raises ``ValueError`` listing the valid names.
    """
    out: list[str] = []
    for raw in names:
        name = str(raw).strip()
        low = name.lower()
        if low in GROUPS and (low != "ga" or name == "ga"):  # "GA" alone is the paper's GA
            out.extend(GROUPS[low])
            continue
        try:
            agent = make_agent(name)
        except ValueError as exc:
            raise ValueError(
                f"unknown agent {name!r}: {exc}; also valid: the groups {list(GROUPS)}"
            ) from exc
        spec = _policy_spec(name)
        out.append(spec if spec is not None else name.upper())
        del agent
    seen: set[str] = set()
    return [a for a in out if not (a in seen or seen.add(a))]  # type: ignore[func-returns-value]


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


def _check_env_options(up: str, name: str, env_options: Any) -> dict[str, Any] | None:
    """``make_agent``'s ``env_options``: :data:`SELECTOR_ENV_OPTIONS` only, selectors only."""
    if env_options is None:
        return None
    if up in GA_AGENTS or up in BLACKBOX_AGENTS or not isinstance(env_options, dict):
        raise ValueError(f"env_options: a mapping of env settings for a selector, not for {name!r}")
    bad = sorted(set(env_options) - set(SELECTOR_ENV_OPTIONS))
    if bad:
        raise ValueError(
            f"env_options: unknown setting(s) {bad}; valid: {list(SELECTOR_ENV_OPTIONS)}"
        )
    out = dict(env_options)
    if {"sa_accept0", "sa_end_ratio"} & set(out):
        check_sa_settings(out.get("sa_accept0", SA_ACCEPT0), out.get("sa_end_ratio", SA_END_RATIO))
    if {"refine_sigma0", "refine_popsize"} & set(out):
        if up not in REFINE_AGENTS:
            raise ValueError(
                f"env_options: refine_sigma0 and refine_popsize are REFINE's, not {name!r}'s "
                "(REFINE takes sigma0 and popsize as its own settings too)"
            )
        check_refine_settings(
            out.get("refine_sigma0", REFINE_SIGMA0), out.get("refine_popsize", REFINE_POPSIZE)
        )
    for key in ("feasible_moves", "feasible_start", "search_margins"):
        if key in out:
            check_bool(out[key], key)
    if "n_control_points" in out and out["n_control_points"] != "auto":
        check_int(out["n_control_points"], "n_control_points", low=2, high=AUTO_N_MAX_LIMIT)
    return out


def make_agent(
    name: str, *, rng: np.random.Generator | None = None, env: Any = None, **params: Any
) -> Any:
    """Build any agent ``eval.py`` accepts from its name.

    Every agent has ``solve(scenario, seed, budget=...)``.

    A :class:`Selector` (classic, FIXED, REFINE, a trained policy) or a solver
    (:class:`GeneticSolver`, :class:`agents.blackbox.BlackBoxSolver`).

    :param name: e.g. ``"SCF-IE"``, ``"OCF-SA"`` (see :func:`parse_agent_name`),
        ``"GA"`` or ``"REF-GA"`` (then ``params`` are GA configuration fields),
        ``"CMA-ES"`` or ``"DE"`` (then ``params`` are the optimizer's settings),
        ``"REFINE"``, ``"PPO"``, ``"PPO-12"`` or ``"PPO:<run dir or model.zip>"``
        (then ``params`` are :class:`agents.ppo.PPOSelector` options such as
        ``deterministic``; without them the loaded model is shared, read-only,
        between the agents built from one name).
    :param rng: the agent's generator (``None``: a fixed default, see
        :class:`agents.base.Selector`); :meth:`Selector.reset` replaces it.
    :param env: if given, the agent is bound to it (:meth:`Selector.bind`).
    :param params: selector parameters, e.g. ``alpha``, ``delta`` or
        ``proportion`` for the choice-function selectors.
    """
    up = name.strip().upper() if isinstance(name, str) else ""
    env_options = _check_env_options(up, name, params.pop("env_options", None))
    if up in GA_AGENTS:
        return GeneticSolver(up, **params)
    if up in BLACKBOX_AGENTS:
        return BlackBoxSolver(up, **params)
    if up in REFINE_AGENTS:
        start = "random" if up.endswith("RANDOM") else "line"
        agent: Selector = RefineOnly(start, rng=rng, **params)
        if env_options:
            agent.env_options = {**agent.env_options, **env_options}
        if env is not None:
            agent.bind(env)
        return agent
    spec = _policy_spec(name.strip()) if isinstance(name, str) else None
    if spec is not None:
        if params:
            path = SHIPPED_POLICIES[spec] if spec in SHIPPED_POLICIES else spec.split(":", 1)[1]
            agent = PPOSelector(path, rng=rng, label=agent_label(spec), **params)
        else:
            agent = copy.copy(_policy(spec))  # a fresh selector over the shared model
            agent.reset(rng if rng is not None else np.random.default_rng(0))
        if env_options:
            agent.env_options = {**agent.env_options, **env_options}
        if env is not None:
            agent.bind(env)
        return agent
    selector, acceptance = parse_agent_name(name)
    if env_options and {"sa_accept0", "sa_end_ratio"} & set(env_options) and acceptance != "SA":
        raise ValueError(
            f"env_options: sa_accept0 and sa_end_ratio need an -SA agent, not {name!r}"
        )
    # Selector validates against the paper's three; SA (not one of them) is set after.
    built = acceptance if acceptance in ACCEPTANCE else "IE"
    if selector.startswith("FIXED-"):
        agent = FixedHeuristic(selector.split("-", 1)[1], built, rng=rng, **params)
    else:
        agent = SELECTORS[selector](built, rng=rng, **params)
    agent.acceptance = acceptance
    if env_options:
        agent.env_options = {**agent.env_options, **env_options}
    if env is not None:
        agent.bind(env)
    return agent
