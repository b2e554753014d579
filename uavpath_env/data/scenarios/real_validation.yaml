name: real_validation
scenarios:
- name: mw-crater
  terrain: {file: ../terrains/maunga_whau.tif, cell_size: 10.0}
  source: [68.8, 90.0, 142.64]
  destination: [791.2, 510.0, 133.88]
  threats:
  - centre: [428.70480434124136, 272.0437951659446, 138.41904172824516]
    radius: 127.54274203595837
    shape: sphere
  - centre: [508.9004618800985, 332.54584293296006, 137.37345215038027]
    radius: 80.92928867535294
    shape: sphere
  observer: null
  d_min: 10.0
  d_max: 50.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: mw-flank-los
  terrain: {file: ../terrains/maunga_whau.tif, cell_size: 10.0}
  source: [129.0, 480.0, 155.8]
  destination: [516.0, 120.0, 147.79999999999998]
  threats:
  - centre: [250.15175765583416, 356.8049028888022, 0.0]
    radius: 65.97379521964406
    shape: cylinder
  observer: [129.0, 480.0, 127.80000000000001]
  d_min: 10.0
  d_max: 50.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: lux-north-south
  terrain: {file: ../terrains/luxembourg_utm32n.tif, cell_size: 750.0}
  source: [7312.5, 1875.0, 520.3966865539551]
  destination: [23400.0, 35625.0, 469.8730712890625]
  threats:
  - centre: [17199.998030635186, 19387.352853939272, 0.0]
    radius: 5317.099743398826
    shape: cylinder
  - centre: [14234.496363437143, 15091.085317722816, 0.0]
    radius: 3099.8043190184
    shape: cylinder
  - centre: [16919.857925691933, 23092.99906263964, 0.0]
    radius: 5207.883615424965
    shape: cylinder
  observer: null
  d_min: 50.0
  d_max: 300.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: lux-west-los
  terrain: {file: ../terrains/luxembourg_utm32n.tif, cell_size: 750.0}
  source: [1462.5, 15000.0, 490.22362670898434]
  destination: [17550.0, 26250.0, 500.4161804199219]
  threats:
  - centre: [7206.389325295664, 18468.338331954365, 493.69961555417876]
    radius: 1887.14680255332
    shape: sphere
  - centre: [9730.132765184326, 20739.227976910257, 495.4491526872035]
    radius: 2441.5373824211047
    shape: sphere
  observer: [1462.5, 15000.0, 317.22362670898434]
  d_min: 50.0
  d_max: 300.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
- name: lux-short
  terrain: {file: ../terrains/luxembourg_utm32n.tif, cell_size: 750.0}
  source: [13162.5, 18750.0, 506.2832946777344]
  destination: [18135.0, 23250.0, 558.4600280761719]
  threats:
  - centre: [16192.55180149947, 21611.783043805382, 538.7024612516537]
    radius: 916.4289634166238
    shape: sphere
  observer: null
  d_min: 50.0
  d_max: 300.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.2, 0.2, 0.2, 0.2, 0.2, 0.0]
  n_min: 3
  n_max: auto
  constraints: feasibility_first
