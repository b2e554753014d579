"""The run machinery: configs, the CLIs, training, evaluation, the job store, the planner."""
