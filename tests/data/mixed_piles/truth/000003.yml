towels: 2
table_distance_m: 0.7737
objects:
  - kind: cup
    box: {x: 412.48, y: 216.7, w: 69.74, h: 65.42, angle_deg: 148.83}
    pixels: 4176
    visible_pixels: 4176
    hidden: 0
    in_view: true
    position_m: [0.12539, -0.03409, 0.73411]
    quaternion_xyzw: [0.691819, 0.146451, 0.516067, 0.483335]
    size_m: [0.1038, 0.0808, 0.08339]
    colour_bgr: [148, 185, 141]
    towel_coloured: false
  - kind: cup
    box: {x: 284.48, y: 250.33, w: 85.65, h: 62.45, angle_deg: 55.2}
    pixels: 4830
    visible_pixels: 4830
    hidden: 0
    in_view: true
    position_m: [-0.04008, 0.02207, 0.72606]
    quaternion_xyzw: [-0.300134, 0.640214, -0.6119, 0.354436]
    size_m: [0.11808, 0.09508, 0.08008]
    colour_bgr: [170, 200, 220]
    towel_coloured: true
  - kind: box
    box: {x: 341.76, y: 58.72, w: 61.34, h: 59.22, angle_deg: 68.86}
    pixels: 3591
    visible_pixels: 3591
    hidden: 0
    in_view: true
    position_m: [0.03125, -0.25763, 0.75274]
    quaternion_xyzw: [-2.6e-05, 5.8e-05, -0.183404, 0.983038]
    size_m: [0.07804, 0.07512, 0.04193]
    colour_bgr: [63, 66, 41]
    towel_coloured: false
  - kind: bottle
    box: {x: 447.47, y: 353.15, w: 165.5, h: 53.16, angle_deg: 152.44}
    pixels: 7450
    visible_pixels: 769
    hidden: 0.8968
    in_view: true
    position_m: [0.15811, 0.17057, 0.73795]
    quaternion_xyzw: [0.153347, 0.69031, -0.18342, 0.682872]
    size_m: [0.0715, 0.0715, 0.22766]
    colour_bgr: [51, 59, 107]
    towel_coloured: false
