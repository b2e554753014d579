"""What ``eval.py`` compares: heuristic selectors and the GAs, behind one interface.

The selectors for ``UAVPath-v0`` are the paper's 21 hyper-heuristics, the FIXED
baselines and PPO; they and the GAs share ``agent.solve(...) -> RunResult``
(:mod:`agents.solver`).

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
    GA_AGENTS,
    SELECTOR_NAMES,
    make_agent,
    parse_agent_name,
)
from agents.runner import RunResult, resolve_scenario, run_agent
from agents.solver import GeneticSolver, Solver

__all__ = [
    "ACCEPTANCE",
    "CLASSIC_AGENTS",
    "FIXED_AGENTS",
    "GA_AGENTS",
    "GeneticSolver",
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
    "Solver",
    "StraightChoiceFunction",
    "make_agent",
    "parse_agent_name",
    "resolve_scenario",
    "run_agent",
]
