#!/usr/bin/env python
"""Train a PPO heuristic selector: ``python train.py [--config F] [key=value ...]``."""

import sys

from experiments.runs.cli import train_main

if __name__ == "__main__":
    sys.exit(train_main())
