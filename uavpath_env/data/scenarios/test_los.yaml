name: test_los
scenarios:
- name: test-ds160-r0.7-los
  terrain:
    generator: diamond_square
    size: [160, 160]
    roughness: 0.7
    max_height: 60.0
    seed: 3001
  source: [14.890595447028707, 147.96158827528157, 18.963968934467516]
  destination: [144.35389212509847, 13.166465816870257, 70.09915877329233]
  threats:
  - centre: [98.86729963154491, 58.9968607994143, 52.434760724651646]
    radius: 24.004306291271757
    shape: sphere
  observer: [14.890595447028707, 147.96158827528157, 9.888943084847337]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: test-ds96-r0.5-los
  terrain:
    generator: diamond_square
    size: [96, 96]
    roughness: 0.5
    max_height: 60.0
    seed: 3002
  source: [7.593147952842825, 89.99884411300127, 61.06901174530766]
  destination: [89.78187783816331, 12.623699360171601, 26.236061028691832]
  threats:
  - centre: [56.94298525797849, 43.57815016075678, 40.16194729300996]
    radius: 15.64282625076535
    shape: sphere
  - centre: [45.66613351335943, 50.56539312586442, 44.173615567228126]
    radius: 10.198685562431612
    shape: sphere
  observer: [7.593147952842825, 89.99884411300127, 24.183545253483697]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: test-hills100-los
  terrain:
    generator: hills
    size: [100, 100]
    n_hills: 80
    max_height: 60.0
    seed: 3003
  source: [8.038818224556657, 85.30360348822126, 48.91378663831216]
  destination: [90.53415706084714, 5.38792492799, 15.411828646991612]
  threats:
  - centre: [43.236519092161174, 51.706436574625364, 34.72119693766048]
    radius: 8.873872543941996
    shape: sphere
  observer: [8.038818224556657, 85.30360348822126, 20.577394595440197]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: test-hills-cyl-los
  terrain:
    generator: hills
    size: [128, 128]
    n_hills: 30
    max_height: 80.0
    seed: 3004
  source: [16.18470705384322, 118.67816276966187, 54.84844741025992]
  destination: [114.85909606468614, 17.379019442444275, 66.01836990886827]
  threats:
  - centre: [59.10847341163691, 81.84695727326499, 0.0]
    radius: 20.096464338786475
    shape: cylinder
  - centre: [53.40335902486165, 82.26174064053332, 0.0]
    radius: 17.67530427152078
    shape: cylinder
  observer: [16.18470705384322, 118.67816276966187, 23.872330451876064]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: test-ds128-3thr-los
  terrain:
    generator: diamond_square
    size: [128, 128]
    roughness: 0.6
    max_height: 60.0
    seed: 3005
  source: [9.342714912835223, 119.00118226550359, 45.49096307797033]
  destination: [120.42017551376007, 17.223788624655423, 64.49247281601966]
  threats:
  - centre: [41.286689529054016, 83.49025630758781, 51.487288960708206]
    radius: 15.985985111559808
    shape: sphere
  - centre: [82.41009103497585, 52.518856348835584, 57.950435844362886]
    radius: 17.345778116707276
    shape: sphere
  - centre: [76.43596248400004, 54.92747451090504, 57.18965521982855]
    radius: 12.77627295045302
    shape: sphere
  observer: [9.342714912835223, 119.00118226550359, 33.62628711794229]
  d_min: 5.0
  d_max: 40.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
- name: christmas-los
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
  observer: [1000.0, 500.0, 219.9432830810547]
  d_min: 100.0
  d_max: 200.0
  theta_min: 50.0
  n_samples: 50
  weights: [0.3, 0.1, 0.3, 0.15, 0.1, 0.05]
  n_min: 3
  n_max: 15
  constraints: feasibility_first
