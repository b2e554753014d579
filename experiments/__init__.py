"""How experiments are run: config, training, evaluation, reports, CLI."""
