"""The problem model (SPEC §1–§5): terrain, scenarios and their files, B-spline paths, the cost.

The bottom layer: it imports nothing from the rest of ``uavpath_env``.
"""
