"""How experiments are run, apart from the problem (``uavpath_env``) and the agents.

Sub-packages, top to bottom: :mod:`experiments.runs` (configs, CLIs, training,
evaluation, the resumable store, the certifying planner),
:mod:`experiments.studies` (the paper's designs, ANOVA, the ablation),
:mod:`experiments.cluster` (Ray, Ray Tune) and :mod:`experiments.report`
(tables, plots, statistics).
"""
