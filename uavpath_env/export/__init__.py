"""Getting a planned path out: ``path.json``, waypoints, GeoJSON, KML, QGroundControl.

An output layer: it uses the model and nothing above it.
"""
