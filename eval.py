#!/usr/bin/env python
"""Compare selectors at equal work: ``python eval.py [--config F] [key=value ...]``."""

import sys

from experiments.runs.cli import eval_main

if __name__ == "__main__":
    sys.exit(eval_main())
