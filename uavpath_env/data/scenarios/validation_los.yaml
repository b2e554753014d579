name: validation_los
scenarios:
- name: validation-00-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 505466217
  source: [14.686592538019665, 112.43096035766655, 72.20216395935913]
  destination: [114.21672319654189, 6.693378840028447, 31.783665297387884]
  threats:
  - centre: [47.26486179628023, 78.32131457344923, 59.0737828670364]
    radius: 11.911951259115067
    shape: sphere
  observer: [14.686592538019665, 112.43096035766655, 54.84815870210157]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: validation-01-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 43679748
  source: [8.937301331345656, 115.16386746061839, 56.59784727675674]
  destination: [108.43071467797674, 12.383773241261162, 45.45205698176434]
  threats:
  - centre: [62.124408119885246, 59.224178311175834, 50.58380358273155]
    radius: 21.434372450497026
    shape: sphere
  - centre: [40.15000056088938, 77.64547166340807, 52.80594260450815]
    radius: 16.317821236094176
    shape: sphere
  observer: [8.937301331345656, 115.16386746061839, 26.193933023720152]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: validation-02-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1815029794
  source: [118.72904250467025, 14.708030164413373, 37.25764368398973]
  destination: [18.55103258963831, 111.85497044077658, 37.24377102231288]
  threats:
  - centre: [78.9347019305163, 62.265836753063255, 37.25151234098215]
    radius: 20.837961026833167
    shape: sphere
  observer: [118.72904250467025, 14.708030164413373, 28.250682496672788]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: validation-03-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 1710984339
  source: [107.97013740473736, 14.622091444683655, 60.198636305705634]
  destination: [17.5407183105197, 108.17698353169371, 40.37229380533934]
  threats:
  - centre: [57.091697001135365, 71.18452321331813, 48.61363317484302]
    radius: 10.97962104226105
    shape: sphere
  - centre: [68.13451917203238, 55.826972761921695, 51.46564060354538]
    radius: 12.859131843505807
    shape: sphere
  observer: [107.97013740473736, 14.622091444683655, 48.85964671804667]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
