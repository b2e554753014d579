"""ANOVA of factorial designs: OLS fits, ``anova_lm`` tables, R², adjusted and predicted R².

The paper (§6.2) analyses the total cost of its Table 3 design by ANOVA and
reports a predicted R² of 0.922 against an adjusted R² of 0.920.  Here:

- :func:`fit` fits an OLS model from a formula (statsmodels);
- :func:`anova_table` is its type-II ANOVA (``anova_lm``) with each term's
  share of the total sum of squares (eta²);
- :func:`press` is the prediction error sum of squares, from the hat matrix
  (``e_i / (1 - h_ii)``, the leave-one-out residuals, without refitting);
- :func:`fit_summary` gives R², adjusted R² and predicted R² (``1 - PRESS / SST``);
- :func:`chi2_by_factor` tests a 0/1 outcome (the feasible rate) against each
  factor (χ² test of independence), for designs where an ANOVA of totals would
  mix two ranges (``feasibility_first``).

statsmodels is an optional dependency (extras ``designs`` and ``dev``):
:func:`require_statsmodels` raises :class:`MissingDependency` with a one-line
message when it is missing.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import stats

__all__ = [
    "MissingDependency",
    "anova_markdown",
    "anova_table",
    "chi2_by_factor",
    "fit",
    "fit_summary",
    "press",
    "require_statsmodels",
]


class MissingDependency(RuntimeError):
    """An optional package the analysis needs is not installed."""


def require_statsmodels() -> Any:
    """Import statsmodels' formula API, or raise :class:`MissingDependency` (one line)."""
    try:
        import statsmodels.formula.api as smf
    except ImportError as exc:
        raise MissingDependency(
            "statsmodels is not installed: pip install 'uavpath[designs]' (or '.[dev]')"
        ) from exc
    return smf


def fit(df: Any, formula: str) -> Any:
    """OLS fit of ``formula`` (patsy syntax, e.g. ``"total ~ C(terrain) + C(mission)"``).

    Parameters
    ----------
    df : pandas.DataFrame
        The design's runs, one row each.
    formula : str

    Returns
    -------
    statsmodels.regression.linear_model.RegressionResultsWrapper
    """
    smf = require_statsmodels()
    return smf.ols(formula, data=df).fit()


def press(result: Any) -> float:
    """Prediction error sum of squares of an OLS fit, ``sum (e_i / (1 - h_ii))^2``.

    ``h_ii`` are the diagonal of the hat matrix ``X (X'X)^+ X'``, from a thin
    QR of the design matrix (rank-revealing through its singular values, so
    collinear columns are handled).

    Parameters
    ----------
    result : statsmodels OLS results

    Returns
    -------
    float
    """
    X = np.asarray(result.model.exog, dtype=np.float64)
    e = np.asarray(result.resid, dtype=np.float64)
    U, s, _ = np.linalg.svd(X, full_matrices=False)
    keep = s > s[0] * max(X.shape) * np.finfo(np.float64).eps
    h = np.einsum("ij,ij->i", U[:, keep], U[:, keep])
    return float(np.sum((e / (1.0 - h)) ** 2))


def fit_summary(result: Any) -> dict[str, float]:
    """R², adjusted R², predicted R² (``1 - PRESS / SST``), n and model degrees of freedom."""
    y = np.asarray(result.model.endog, dtype=np.float64)
    sst = float(np.sum((y - y.mean()) ** 2))
    p = press(result)
    return {
        "n": float(result.nobs),
        "df_model": float(result.df_model),
        "r2": float(result.rsquared),
        "adj_r2": float(result.rsquared_adj),
        "pred_r2": 1.0 - p / sst if sst > 0 else float("nan"),
        "press": p,
    }


def anova_table(result: Any, typ: int = 2) -> Any:
    """The ANOVA table (``statsmodels.stats.anova.anova_lm``) with an ``eta_sq`` column.

    ``eta_sq`` is each row's sum of squares over the total sum of squares.
    """
    require_statsmodels()
    from statsmodels.stats.anova import anova_lm

    tab = anova_lm(result, typ=typ)
    y = np.asarray(result.model.endog, dtype=np.float64)
    sst = float(np.sum((y - y.mean()) ** 2))
    tab["eta_sq"] = tab["sum_sq"] / sst
    return tab


def anova_markdown(result: Any, title: str = "", typ: int = 2) -> str:
    """The ANOVA table and the fit summary as Markdown."""
    tab = anova_table(result, typ)
    s = fit_summary(result)
    lines = []
    if title:
        lines += [f"**{title}** (OLS, type-{typ} sums of squares)", ""]
    lines += ["| term | df | sum sq | F | p | eta² |", "|---|---|---|---|---|---|"]
    for term, row in tab.iterrows():
        f = "" if not np.isfinite(row["F"]) else f"{row['F']:.4g}"
        p = "" if not np.isfinite(row["PR(>F)"]) else f"{row['PR(>F)']:.3g}"
        lines.append(
            f"| {_term_label(str(term))} | {int(row['df'])} | {row['sum_sq']:.4g} | {f} | {p} | "
            f"{row['eta_sq']:.4f} |"
        )
    lines += [
        "",
        f"n = {int(s['n'])}, model df = {int(s['df_model'])}: R² = {s['r2']:.4f}, "
        f"adjusted R² = {s['adj_r2']:.4f}, predicted R² (PRESS) = {s['pred_r2']:.4f}",
    ]
    return "\n".join(lines)


def _term_label(term: str) -> str:
    return term.replace("C(", "").replace(")", "")


def chi2_by_factor(df: Any, outcome: str, factors: Sequence[str]) -> Any:
    """χ² test of independence of a 0/1 ``outcome`` and each factor.

    Returns
    -------
    pandas.DataFrame
        One row per factor: ``chi2``, ``dof``, ``p`` and the outcome's rate
        per level (``levels``: ``{level: rate}``).
    """
    import pandas as pd

    rows = []
    for f in factors:
        tab = pd.crosstab(df[f], df[outcome].astype(bool))
        tab = tab.reindex(columns=pd.Index([False, True]), fill_value=0)
        if tab.shape[0] < 2 or (tab.sum(axis=0) == 0).any():
            chi2, p, dof = float("nan"), float("nan"), tab.shape[0] - 1
        else:
            chi2, p, dof, _ = stats.chi2_contingency(tab.to_numpy())
        rate = (tab[True] / tab.sum(axis=1)).to_dict()
        rows.append(
            {"factor": f, "chi2": float(chi2), "dof": int(dof), "p": float(p), "levels": rate}
        )
    return pd.DataFrame(rows)
