"""The search moves: the low-level heuristics (SPEC §6), acceptance, the path box, the repair.

Above the model, beside the outputs (independent of them), below the envs.
"""
