"""Pictures of scenarios and paths (matplotlib) and the interactive 3-D view (plotly).

An output layer: it uses the model and nothing above it.
"""
