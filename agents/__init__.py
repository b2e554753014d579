"""Heuristic selectors for ``UAVPath-v0``: the paper's 21 hyper-heuristics and baselines.

>>> from agents import make_agent, run_agent
>>> result = run_agent("SCF-IE", "A-smooth", seed=0, budget=200)
>>> result.best_total <= result.trace[0]
True
"""

from agents.base import ACCEPTANCE, Selector
from agents.classic import (
    SELECTORS,
    ChoiceFunctionSelector,
    FixedHeuristic,
    Greedy,
    RandomDescent,
    RandomPermutationDescent,
    RankedChoiceFunction,
    RouletteChoiceFunction,
    SimpleRandom,
    StraightChoiceFunction,
)
from agents.registry import (
    CLASSIC_AGENTS,
    FIXED_AGENTS,
    SELECTOR_NAMES,
    make_agent,
    parse_agent_name,
)
from agents.runner import RunResult, resolve_scenario, run_agent, run_many

__all__ = [
    "ACCEPTANCE",
    "CLASSIC_AGENTS",
    "FIXED_AGENTS",
    "SELECTORS",
    "SELECTOR_NAMES",
    "ChoiceFunctionSelector",
    "FixedHeuristic",
    "Greedy",
    "RandomDescent",
    "RandomPermutationDescent",
    "RankedChoiceFunction",
    "RouletteChoiceFunction",
    "RunResult",
    "Selector",
    "SimpleRandom",
    "StraightChoiceFunction",
    "make_agent",
    "parse_agent_name",
    "resolve_scenario",
    "run_agent",
    "run_many",
]
