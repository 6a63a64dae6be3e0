towels: 1
table_distance_m: 0.7581
objects:
  - kind: cup
    box: {x: 180.14, y: 108.32, w: 92.21, h: 73.3, angle_deg: 41.88}
    pixels: 5737
    visible_pixels: 0
    hidden: 1
    in_view: true
    position_m: [-0.19523, -0.1699, 0.71901]
    quaternion_xyzw: [-0.604799, 0.366489, -0.205668, 0.676465]
    size_m: [0.10037, 0.07737, 0.09816]
    colour_bgr: [55, 48, 12]
    towel_coloured: false
  - kind: cup
    box: {x: 247.32, y: 218.73, w: 82.21, h: 67.48, angle_deg: 73.02}
    pixels: 5097
    visible_pixels: 489
    hidden: 0.9041
    in_view: true
    position_m: [-0.09104, -0.02788, 0.71938]
    quaternion_xyzw: [-0.351484, -0.613499, 0.689517, -0.156986]
    size_m: [0.09829, 0.07529, 0.10693]
    colour_bgr: [40, 50, 200]
    towel_coloured: true
  - kind: bottle
    box: {x: 227.24, y: 352.13, w: 145, h: 50.92, angle_deg: 148.27}
    pixels: 5955
    visible_pixels: 5955
    hidden: 0
    in_view: true
    position_m: [-0.10579, 0.14174, 0.72318]
    quaternion_xyzw: [-0.287688, 0.646499, 0.583823, -0.398026]
    size_m: [0.06993, 0.06993, 0.19074]
    colour_bgr: [38, 133, 70]
    towel_coloured: false
