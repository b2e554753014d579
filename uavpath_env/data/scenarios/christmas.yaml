# The peer scenario on Christmas Island (Phung & Ha 2021, SPSO), in world
# units: the GeoTIFF's 5 m pixels, pixel (i, j) at x = 5 i, y = 5 j metres.
# Start (200, 100) px and goal (800, 800) px, both 150 m above the ground;
# allowed height above ground 100-200 m; six vertical cylinder threats
# (pixel centre and radius times 5).  The terrain and its licence:
# ../terrains/christmas.tif, ../terrains/christmas.LICENSE.txt
name: christmas
terrain: {file: ../terrains/christmas.tif, cell_size: 5.0}
source: {xy: [1000.0, 500.0], clearance: 150.0}
destination: {xy: [4000.0, 4000.0], clearance: 150.0}
d_min: 100.0
d_max: 200.0
theta_min: 50.0
n_samples: 50
weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
n_min: 3
n_max: 15
threats:
  - {centre: [2000.0, 2500.0, 0.0], radius: 400.0, shape: cylinder}
  - {centre: [3000.0, 1000.0, 0.0], radius: 350.0, shape: cylinder}
  - {centre: [2500.0, 1750.0, 0.0], radius: 400.0, shape: cylinder}
  - {centre: [1750.0, 1000.0, 0.0], radius: 350.0, shape: cylinder}
  - {centre: [3500.0, 2750.0, 0.0], radius: 350.0, shape: cylinder}
  - {centre: [3250.0, 3750.0, 0.0], radius: 400.0, shape: cylinder}
