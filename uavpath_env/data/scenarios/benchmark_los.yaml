name: benchmark_los
scenarios:
- name: A-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 101
  source: [8.0, 10.0, 43.375712869263225]
  destination: [118.0, 120.0, 45.632366645907275]
  threats:
  - centre: [67.04594457276202, 61.99435840086057, 44.51471068319561]
    radius: 21.018796257424977
    shape: sphere
  observer: [8.0, 10.0, 25.375712869263225]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: B-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 60
    max_height: 60.0
    seed: 102
  source: [10.0, 118.0, 20.0]
  destination: [120.0, 8.0, 30.21236386754375]
  threats:
  - centre: [56.583672160237555, 75.56180434629772, 24.132380483110616]
    radius: 13.992939646558519
    shape: sphere
  observer: [10.0, 118.0, 2.0]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: C-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 103
  source: [8.0, 10.0, 42.65095240854357]
  destination: [118.0, 120.0, 74.36687753220782]
  threats:
  - centre: [42.87565668072259, 48.661470027916344, 53.2523069744554]
    radius: 13.328250146954717
    shape: sphere
  observer: [8.0, 10.0, 24.650952408543567]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: D-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.65
    max_height: 60.0
    seed: 104
  source: [120.0, 10.0, 51.43009979300987]
  destination: [10.0, 118.0, 35.331562305763995]
  threats:
  - centre: [41.882846607376955, 79.4502522587052, 40.52780891958297]
    radius: 16.28653020852196
    shape: sphere
  observer: [120.0, 10.0, 33.43009979300987]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
