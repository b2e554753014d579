"""Deprecated: the evaluation report moved to :mod:`experiments.report`.

This module only re-exports the public names of :mod:`experiments.report`
(``statistics`` is now :func:`experiments.report.compare_agents`) and warns
on import; it goes when ``agents/evaluation.py`` moves to ``experiments``.
"""

import warnings

from experiments.report import (
    CLASSIC_PATTERN,
    CONSTRAINTS,
    F1_POINTS,
    INFEASIBILITY_COLUMNS,
    REFERENCE_AGENT,
    SUMMARY_COLUMNS,
    ReportPaths,
    boxplot,
    compare_agents,
    convergence_plot,
    holm,
    infeasibility,
    is_classic,
    summarize,
    tukey_pairs,
    write_report,
)

__all__ = [
    "CLASSIC_PATTERN",
    "CONSTRAINTS",
    "F1_POINTS",
    "INFEASIBILITY_COLUMNS",
    "REFERENCE_AGENT",
    "SUMMARY_COLUMNS",
    "ReportPaths",
    "boxplot",
    "compare_agents",
    "convergence_plot",
    "holm",
    "infeasibility",
    "is_classic",
    "summarize",
    "tukey_pairs",
    "write_report",
]

warnings.warn(
    "agents.report is deprecated; import experiments.report instead",
    DeprecationWarning,
    stacklevel=2,
)
