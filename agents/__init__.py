"""What ``eval.py`` compares: heuristic selectors and the GAs, behind one interface.

The selectors for ``UAVPath-v0`` are the paper's 21 hyper-heuristics, their
seven simulated-annealing variants (``classic+``), the FIXED baselines and PPO;
they, the GAs and the black-box optimizers CMA-ES and DE share ``agent.solve(...) -> RunResult``
(:mod:`agents.solver`), and :func:`make_agent` builds every one of them by name.

>>> from agents import make_agent, run_agent
>>> result = run_agent("SCF-IE", "A-smooth", seed=0, budget=200)
>>> result.best_total <= result.trace[0]
True
>>> make_agent("CMA-ES").solve(result.scenario, 0, budget=200).evaluations <= 200
True
"""

from agents.base import ACCEPTANCE, Selector
from agents.blackbox import BLACKBOX_AGENTS, BlackBoxSolver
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
from agents.episode import run_episode
from agents.registry import (
    ACCEPTANCE_PLUS,
    CLASSIC_AGENTS,
    CLASSIC_PLUS_AGENTS,
    FIXED_AGENTS,
    GA_AGENTS,
    SELECTOR_NAMES,
    agent_label,
    expand_agents,
    is_learned,
    make_agent,
    parse_agent_name,
)
from agents.result import RunResult
from agents.runner import resolve_scenario, run_agent
from agents.solver import GeneticSolver, Solver

__all__ = [
    "ACCEPTANCE",
    "ACCEPTANCE_PLUS",
    "BLACKBOX_AGENTS",
    "BlackBoxSolver",
    "CLASSIC_AGENTS",
    "CLASSIC_PLUS_AGENTS",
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
    "agent_label",
    "expand_agents",
    "is_learned",
    "make_agent",
    "parse_agent_name",
    "resolve_scenario",
    "run_agent",
    "run_episode",
]
