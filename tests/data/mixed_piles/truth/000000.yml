towels: 3
table_distance_m: 0.7251
objects:
  - kind: box
    box: {x: 216.96, y: 128.46, w: 60.29, h: 32.82, angle_deg: 175.83}
    pixels: 1913
    visible_pixels: 142
    hidden: 0.9258
    in_view: true
    position_m: [-0.1346, -0.14679, 0.69755]
    quaternion_xyzw: [0.706634, -0.025737, -0.025698, 0.706644]
    size_m: [0.07022, 0.05508, 0.0312]
    colour_bgr: [91, 132, 74]
    towel_coloured: false
  - kind: cup
    box: {x: 159.2, y: 355.4, w: 76.88, h: 69.61, angle_deg: 68.77}
    pixels: 5245
    visible_pixels: 5245
    hidden: 0
    in_view: true
    position_m: [-0.20865, 0.14744, 0.68126]
    quaternion_xyzw: [-0.408342, 0.577308, 0.39019, 0.589681]
    size_m: [0.10803, 0.08503, 0.09187]
    colour_bgr: [125, 116, 120]
    towel_coloured: false
  - kind: box
    box: {x: 157.98, y: 188.6, w: 68.36, h: 49.44, angle_deg: 160.35}
    pixels: 3274
    visible_pixels: 3254
    hidden: 0.0061
    in_view: true
    position_m: [-0.21116, -0.0666, 0.69413]
    quaternion_xyzw: [-0.696744, 0.120706, -0.120643, 0.696723]
    size_m: [0.07446, 0.06192, 0.05331]
    colour_bgr: [190, 90, 30]
    towel_coloured: true
  - kind: box
    box: {x: 358.76, y: 228.45, w: 139.76, h: 70.07, angle_deg: 85.38}
    pixels: 9792
    visible_pixels: 74
    hidden: 0.9924
    in_view: true
    position_m: [0.05241, -0.01472, 0.71215]
    quaternion_xyzw: [-0.000217, 0.000197, -0.735038, 0.678026]
    size_m: [0.18613, 0.09308, 0.02592]
    colour_bgr: [40, 210, 235]
    towel_coloured: true
  - kind: cup
    box: {x: 428.63, y: 317.09, w: 86.39, h: 77, angle_deg: 53.34}
    pixels: 5110
    visible_pixels: 0
    hidden: 1
    in_view: true
    position_m: [0.13845, 0.1026, 0.68727]
    quaternion_xyzw: [0.756677, -0.653788, 9e-06, -6e-06]
    size_m: [0.11397, 0.09097, 0.07565]
    colour_bgr: [96, 94, 41]
    towel_coloured: false
  - kind: box
    box: {x: 351.72, y: 202.33, w: 151.32, h: 76.33, angle_deg: 72.5}
    pixels: 11549
    visible_pixels: 916
    hidden: 0.9207
    in_view: true
    position_m: [0.04104, -0.04724, 0.68302]
    quaternion_xyzw: [0.806417, 0.591348, -0.000115, 0.000281]
    size_m: [0.1922, 0.0967, 0.03235]
    colour_bgr: [20, 63, 63]
    towel_coloured: false
  - kind: box
    box: {x: 359.3, y: 150.03, w: 77.13, h: 68.96, angle_deg: 106.06}
    pixels: 5297
    visible_pixels: 4933
    hidden: 0.0687
    in_view: true
    position_m: [0.0468, -0.10639, 0.63582]
    quaternion_xyzw: [-0.000181, 0.000194, 0.798933, 0.60142]
    size_m: [0.08191, 0.07944, 0.06211]
    colour_bgr: [105, 95, 86]
    towel_coloured: false
