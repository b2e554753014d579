name: real_test
scenarios:
- name: olinda-across
  terrain: {file: ../terrains/upstream/olinda_dem_utm25s.tif, cell_size: 89.99406734945116}
  source: [593.9608445063776, 989.9347408439628, 169.4]
  destination: [9305.386563933249, 8909.412667595665, 90.0]
  threats:
  - centre: [6363.072130524179, 6388.98751599448, 116.1171461870445]
    radius: 1226.9001774451558
    shape: sphere
  - centre: [5910.984684783512, 5562.931054919237, 122.12068424258754]
    radius: 1704.464506107028
    shape: sphere
  - centre: [3388.218506154444, 4149.458650725397, 141.12235426389736]
    radius: 1702.0947716278213
    shape: sphere
  observer: null
  d_min: 30.0
  d_max: 150.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: olinda-inland-los
  terrain: {file: ../terrains/upstream/olinda_dem_utm25s.tif, cell_size: 89.99406734945116}
  source: [989.9347408439628, 7424.51055632972, 127.5]
  destination: [6929.543185907739, 2969.804222531888, 119.0]
  threats:
  - centre: [3820.495194354989, 5237.625633267291, 0.0]
    radius: 997.5138757827789
    shape: cylinder
  - centre: [3294.249318522618, 5515.2313051012, 0.0]
    radius: 1152.9855052212713
    shape: cylinder
  observer: [989.9347408439628, 7424.51055632972, 39.5]
  d_min: 30.0
  d_max: 150.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: olinda-short
  terrain: {file: ../terrains/upstream/olinda_dem_utm25s.tif, cell_size: 89.99406734945116}
  source: [3959.738963375851, 5444.641074641796, 106.99999999999991]
  destination: [5444.641074641796, 6434.5758154857585, 96.75000000000004]
  threats:
  - centre: [4625.256790422745, 5975.292007861014, 0.0]
    radius: 259.7960168165626
    shape: cylinder
  observer: null
  d_min: 30.0
  d_max: 150.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: christmas
  terrain: {file: ../terrains/christmas.tif, cell_size: 5.0}
  source: [1000.0, 500.0, 367.9432830810547]
  destination: [4000.0, 4000.0, 319.69691467285156]
  threats:
  - centre: [2000.0, 2500.0, 0.0]
    radius: 400.0
    shape: cylinder
  - centre: [3000.0, 1000.0, 0.0]
    radius: 350.0
    shape: cylinder
  - centre: [2500.0, 1750.0, 0.0]
    radius: 400.0
    shape: cylinder
  - centre: [1750.0, 1000.0, 0.0]
    radius: 350.0
    shape: cylinder
  - centre: [3500.0, 2750.0, 0.0]
    radius: 350.0
    shape: cylinder
  - centre: [3250.0, 3750.0, 0.0]
    radius: 400.0
    shape: cylinder
  observer: null
  d_min: 100.0
  d_max: 200.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
