"""The cluster backend: Ray for evaluation jobs and design tasks, Ray Tune for sweeps.

Ray is an optional extra (``pip install uavpath[ray]``); it is imported only when used.
"""
