# The paper's four benchmark terrains (Table 4: A, B smooth; C, D rough),
# 128 x 128 nodes at 1 m, heights scaled to [0, 60] m, one spherical threat
# each placed across the straight route, endpoints near opposite corners
# 20 m above the ground.  Other fields are the paper's Table 1 defaults.
name: benchmark
defaults:
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: 15
scenarios:
  - name: A-smooth
    terrain: {generator: hills, size: 128, n_hills: 40, max_height: 60.0, seed: 101}
    source: {xy: [8.0, 10.0], clearance: 20.0}
    destination: {xy: [118.0, 120.0], clearance: 20.0}
    threats: {seed: 1, count: 1, shape: sphere}
  - name: B-smooth
    terrain: {generator: hills, size: 128, n_hills: 60, max_height: 60.0, seed: 102}
    source: {xy: [10.0, 118.0], clearance: 20.0}
    destination: {xy: [120.0, 8.0], clearance: 20.0}
    threats: {seed: 2, count: 1, shape: sphere}
  - name: C-rough
    terrain: {generator: diamond_square, size: 128, roughness: 0.6, max_height: 60.0, seed: 103}
    source: {xy: [8.0, 10.0], clearance: 20.0}
    destination: {xy: [118.0, 120.0], clearance: 20.0}
    threats: {seed: 3, count: 1, shape: sphere}
  - name: D-rough
    terrain: {generator: diamond_square, size: 128, roughness: 0.65, max_height: 60.0, seed: 104}
    source: {xy: [120.0, 10.0], clearance: 20.0}
    destination: {xy: [10.0, 118.0], clearance: 20.0}
    threats: {seed: 4, count: 1, shape: sphere}
