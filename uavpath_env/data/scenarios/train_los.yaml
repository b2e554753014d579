name: train_los
scenarios:
- name: train-00-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 437485271
  source: [118.06875112968258, 12.330960825992625, 33.33996309566096]
  destination: [14.018791456980386, 113.93476037462533, 41.41548214601168]
  threats:
  - centre: [53.18580094597645, 80.25011050529407, 38.5526204414028]
    radius: 19.45524592511834
    shape: sphere
  observer: [118.06875112968258, 12.330960825992625, 3.961108768955172]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-01-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 1940026651
  source: [6.549395941318211, 119.68227734479876, 22.057209131978418]
  destination: [109.75479618032772, 8.733657626400507, 36.03419438316061]
  threats:
  - centre: [47.834456634686155, 81.0798796062428, 27.258017431415738]
    radius: 12.198008202132613
    shape: sphere
  - centre: [69.03635241969269, 52.38308935738241, 30.528118766361352]
    radius: 13.507755496695108
    shape: sphere
  observer: [6.549395941318211, 119.68227734479876, 15.607534458744315]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-02-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1298762347
  source: [115.70345262736762, 116.36843392764588, 51.066864685060985]
  destination: [10.886304588421027, 15.844676426766027, 69.1500236619429]
  threats:
  - centre: [65.91560466187268, 71.53999617290516, 59.40464804178338]
    radius: 20.785896080904926
    shape: sphere
  observer: [115.70345262736762, 116.36843392764588, 43.87903141877023]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-03-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 637392096
  source: [112.25794721995085, 111.09816665671383, 61.0012921242311]
  destination: [9.61016378977904, 12.63242745529841, 88.4532234915622]
  threats:
  - centre: [50.27224590197023, 55.991072433168796, 76.99702895887076]
    radius: 13.115140359263258
    shape: sphere
  - centre: [51.4031995912934, 54.77153629143739, 77.00244637967366]
    radius: 20.07508350082006
    shape: sphere
  observer: [112.25794721995085, 111.09816665671383, 37.087371526795636]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-04-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1561317210
  source: [115.81568611077009, 112.76744267830355, 24.616683360345476]
  destination: [8.002921664020919, 8.10866253929211, 37.518005384344264]
  threats:
  - centre: [45.5504274559372, 49.247365342174454, 32.7444491219123]
    radius: 17.692005144047524
    shape: sphere
  observer: [115.81568611077009, 112.76744267830355, 2.0]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-05-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 925066398
  source: [112.54031278251966, 110.04813239829011, 61.38406603271932]
  destination: [18.168137938335263, 9.998507160270684, 39.31135991644625]
  threats:
  - centre: [68.04619646214181, 69.58408669083387, 51.76033358759364]
    radius: 20.955521354918986
    shape: sphere
  - centre: [58.60646080073262, 53.69888243594837, 48.86629266061954]
    radius: 16.123407219509645
    shape: sphere
  observer: [112.54031278251966, 110.04813239829011, 40.995903115464415]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-06-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1109643081
  source: [117.63282995236622, 10.132457502496528, 31.806724293548356]
  destination: [13.980883186255618, 110.49292282669511, 51.451146394563814]
  threats:
  - centre: [63.7341943190751, 57.25492868486084, 41.54207265372016]
    radius: 20.0753061374309
    shape: sphere
  observer: [117.63282995236622, 10.132457502496528, 16.331475417568846]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-07-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 116286167
  source: [118.15324039068886, 113.17200132233829, 60.416599838069594]
  destination: [16.712950383759882, 14.515192114066947, 34.0120425205038]
  threats:
  - centre: [85.84044161459856, 82.02116427065857, 52.04150731351188]
    radius: 19.574553851758026
    shape: sphere
  - centre: [58.58808064046547, 47.85448194698598, 43.9509866188115]
    radius: 16.80751360737605
    shape: sphere
  observer: [118.15324039068886, 113.17200132233829, 50.49994976206973]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-08-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 763822761
  source: [108.15612792722948, 108.16350891838127, 43.46581233006565]
  destination: [16.67574449615549, 9.11139693102087, 27.267000337354155]
  threats:
  - centre: [65.19077535681755, 65.4228283071252, 36.19144983638406]
    radius: 12.812710524893246
    shape: sphere
  observer: [108.15612792722948, 108.16350891838127, 37.6333413419573]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-09-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 1564250436
  source: [10.501827963445345, 6.983113568329618, 68.66735995071006]
  destination: [117.07715448598566, 110.16175741953677, 17.613600067621874]
  threats:
  - centre: [53.241351800741235, 39.80403841294174, 50.24181274870533]
    radius: 20.819415921612222
    shape: sphere
  - centre: [76.11129456181219, 67.68183615441367, 37.912870531847915]
    radius: 13.705871417074801
    shape: sphere
  observer: [10.501827963445345, 6.983113568329618, 48.23854235819838]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-10-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1486769385
  source: [108.1853837191122, 109.86999185284968, 82.74039412846821]
  destination: [13.154732786707912, 18.00449451054095, 11.642491838352994]
  threats:
  - centre: [57.43840065653026, 56.106101769575645, 43.01382999595321]
    radius: 13.590437237020746
    shape: sphere
  observer: [108.1853837191122, 109.86999185284968, 59.968371504267836]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-11-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 614924528
  source: [119.60810494356483, 9.050021710105671, 65.50700234706984]
  destination: [13.504208900969322, 119.34433420554296, 60.720741871646695]
  threats:
  - centre: [66.55383705837313, 65.60197681169593, 63.08216089769224]
    radius: 11.110174981630017
    shape: sphere
  - centre: [71.31832029170845, 67.86739351272266, 63.13440436257957]
    radius: 18.009464898083813
    shape: sphere
  observer: [119.60810494356483, 9.050021710105671, 28.12248426365642]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-12-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1594098579
  source: [16.264212891600504, 9.378142528331681, 51.526123078211214]
  destination: [109.72291138346861, 114.37967454917376, 55.47791944241014]
  threats:
  - centre: [73.19341371029475, 67.84751658366089, 53.8180029440674]
    radius: 18.671091034797
    shape: sphere
  observer: [16.264212891600504, 9.378142528331681, 43.9060522560916]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-13-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 308753499
  source: [7.3530392889930525, 111.60615862953259, 68.0696475689909]
  destination: [114.96587995623202, 14.89277680946897, 44.62434017216763]
  threats:
  - centre: [60.29814375402353, 57.9978798458998, 55.881973835383775]
    radius: 16.121010351929325
    shape: sphere
  - centre: [84.87039689021483, 47.108203496148924, 51.740947157714324]
    radius: 18.81469096955755
    shape: sphere
  observer: [7.3530392889930525, 111.60615862953259, 45.12466255688712]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-14-smooth-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 40
    max_height: 60.0
    seed: 1273408424
  source: [13.788419277315263, 114.15529970456856, 58.98577564261596]
  destination: [108.04422586670168, 17.754153048710005, 40.44997345265273]
  threats:
  - centre: [63.10914496357827, 63.080558142921454, 49.22457527207503]
    radius: 18.948606882280853
    shape: sphere
  observer: [13.788419277315263, 114.15529970456856, 33.32403467122881]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: train-15-rough-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 1212654527
  source: [119.46972163311756, 14.494575021685796, 80.04353567227845]
  destination: [14.059761423313539, 120.26278354078433, 36.34014482082658]
  threats:
  - centre: [76.54334152656867, 62.322738699450724, 61.26018641183996]
    radius: 13.542159593098441
    shape: sphere
  - centre: [46.36181244863146, 84.36125814664503, 50.456120257128305]
    radius: 18.526286419648756
    shape: sphere
  observer: [119.46972163311756, 14.494575021685796, 52.758223934140815]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
