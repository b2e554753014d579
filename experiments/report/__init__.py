"""Evaluation reports: summary tables, significance tests, plots, Markdown and HTML.

Input is the long results table of an evaluation, one row per agent x scenario
x seed (columns ``agent``, ``scenario``, ``seed``, ``total`` and, optionally,
``feasible``, ``violation``, ``objective``, ``evals_to_feasible``, ``n1..n6``,
``f1..f6``, ``evaluations``, ``steps``, ``wall_seconds``), and the best-so-far
traces of the runs.  Lower total is better everywhere.  Under the default
``feasibility_first`` constraints (SPEC §4) a feasible path's total is its
objective ``J <= J_max = w5 + w6`` and an infeasible one's ``J_max + 1 + V``,
so means of totals mix two ranges: the report ranks and tests on totals
(rank statistics order feasibility first correctly) and shows beside them the
feasible rate and the mean ``J`` of the feasible runs.  Optional columns that
a results table lacks (older results) are reported as "n/a".

Modules
-------
stats
    Summaries: :func:`summarize`, :func:`infeasibility`, ranks, Formula-1 points.
significance
    Tests: :func:`compare_agents` (Friedman, Holm-corrected Wilcoxon, ANOVA,
    Tukey HSD), :func:`holm`, :func:`tukey_pairs`.
plots
    The PNG figures: :func:`convergence_plot`, :func:`boxplot`,
    :func:`best_path_plot`.
document
    :class:`Block` lists written as Markdown and as HTML.
significance_section
    The report's "Statistics" section, from the tests' results.
sections
    The other sections and :func:`write_report`, which writes
    ``summary.csv``, ``statistics.json``, ``report.md``, ``report.html`` and
    ``plots/*.png`` in one directory, every file atomically.

``stats``, ``significance``, ``significance_section`` and ``document``
import no matplotlib, and neither does this package: the names of ``plots``
and ``sections`` are imported on first use, so ``from experiments.report
import summarize`` works where matplotlib is not installed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from experiments.report.document import Block, to_html, to_markdown
from experiments.report.significance import compare_agents, holm, tukey_pairs
from experiments.report.stats import (
    CLASSIC_PATTERN,
    CONSTRAINTS,
    F1_POINTS,
    INFEASIBILITY_COLUMNS,
    REFERENCE_AGENT,
    SUMMARY_COLUMNS,
    block_ranks,
    infeasibility,
    is_classic,
    summarize,
)

if TYPE_CHECKING:
    from experiments.report.plots import best_path_plot, boxplot, convergence_plot
    from experiments.report.sections import ReportPaths, write_report

#: Names that need matplotlib, and the module of each (imported on first use).
_LAZY = {
    "best_path_plot": "plots",
    "boxplot": "plots",
    "convergence_plot": "plots",
    "ReportPaths": "sections",
    "write_report": "sections",
}

__all__ = [
    "CLASSIC_PATTERN",
    "CONSTRAINTS",
    "F1_POINTS",
    "INFEASIBILITY_COLUMNS",
    "REFERENCE_AGENT",
    "SUMMARY_COLUMNS",
    "Block",
    "ReportPaths",
    "block_ranks",
    "best_path_plot",
    "boxplot",
    "compare_agents",
    "convergence_plot",
    "holm",
    "infeasibility",
    "is_classic",
    "summarize",
    "to_html",
    "to_markdown",
    "tukey_pairs",
    "write_report",
]


def __getattr__(name: str) -> Any:
    """Import a plotting name from its module on first use (PEP 562)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    """List the module's names, the lazily imported ones included."""
    return sorted({*globals(), *_LAZY})
