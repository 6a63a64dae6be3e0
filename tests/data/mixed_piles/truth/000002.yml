towels: 1
table_distance_m: 0.7439
objects:
  - kind: cup
    box: {x: 447.34, y: 203.48, w: 83.7, h: 56.8, angle_deg: 173.62}
    pixels: 4252
    visible_pixels: 4252
    hidden: 0
    in_view: true
    position_m: [0.15936, -0.04509, 0.70125]
    quaternion_xyzw: [0.70614, 0.036988, -0.115223, 0.697655]
    size_m: [0.10765, 0.08465, 0.07133]
    colour_bgr: [24, 69, 47]
    towel_coloured: false
  - kind: cup
    box: {x: 252, y: 320.73, w: 82.38, h: 67.66, angle_deg: 121.72}
    pixels: 4154
    visible_pixels: 4081
    hidden: 0.0176
    in_view: true
    position_m: [-0.0917, 0.11096, 0.70871]
    quaternion_xyzw: [-0.668236, 0.743949, 1.5e-05, -8e-06]
    size_m: [0.10982, 0.08682, 0.07029]
    colour_bgr: [178, 170, 205]
    towel_coloured: false
  - kind: can
    box: {x: 359.85, y: 178.85, w: 89.27, h: 65.08, angle_deg: 85.91}
    pixels: 5712
    visible_pixels: 5712
    hidden: 0
    in_view: true
    position_m: [0.0539, -0.07726, 0.70059]
    quaternion_xyzw: [0.480578, 0.51868, 0.551682, -0.442338]
    size_m: [0.08653, 0.08653, 0.10967]
    colour_bgr: [150, 50, 120]
    towel_coloured: true
  - kind: bottle
    box: {x: 171.76, y: 229.25, w: 185.15, h: 55.95, angle_deg: 143.86}
    pixels: 8768
    visible_pixels: 0
    hidden: 1
    in_view: true
    position_m: [-0.21228, -0.00361, 0.7068]
    quaternion_xyzw: [0.522659, -0.476239, 0.702989, -0.076361]
    size_m: [0.07411, 0.07411, 0.23422]
    colour_bgr: [209, 149, 157]
    towel_coloured: false
