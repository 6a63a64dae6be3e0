# Polygonal models of spread garments (source 003, section 4.2.1), learned by
# graspflow garments train --data out/garments/train --out models/garments.yaml
# from 120 labelled outlines (docs/garments.md).
models:
  - category: towel
    contour_points: 10
    vertices: [top_left, top_right, bottom_right, bottom_left]
    angle_class: [0, 0, 0, 0]
    length_class: [0, 1, 0, 1]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.5708, 0.05]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.297858, 0.0250682]
      - [0.201788, 0.0250802]
  - category: trousers
    contour_points: 14
    vertices: [left_waist, right_waist, right_leg_outer, right_leg_inner, crotch, left_leg_inner, left_leg_outer]
    angle_class: [0, 0, 1, 2, 3, 2, 1]
    length_class: [0, 1, 2, 3, 3, 2, 1]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.60885, 0.05]
      - [1.54829, 0.05]
      - [1.70071, 0.055151]
      - [5.99226, 0.0882956]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.130824, 0.0162477]
      - [0.230848, 0.0105959]
      - [0.0522437, 0.00998575]
      - [0.151367, 0.00864844]
  - category: short_sleeved_shirt
    contour_points: 20
    vertices: [bottom_left, left_armpit, left_sleeve_bottom, left_sleeve_top, left_shoulder, right_shoulder, right_sleeve_top, right_sleeve_bottom, right_armpit, bottom_right]
    angle_class: [0, 1, 2, 2, 3, 3, 2, 2, 1, 0]
    length_class: [0, 1, 2, 3, 4, 3, 2, 1, 0, 5]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.59177, 0.05]
      - [5.03491, 0.188124]
      - [1.80772, 0.127568]
      - [2.32424, 0.0945553]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.145243, 0.0125699]
      - [0.043463, 0.0103782]
      - [0.032151, 0.005]
      - [0.0920553, 0.00820688]
      - [0.174118, 0.0203055]
      - [0.172738, 0.0200747]
  - category: long_sleeved_shirt
    contour_points: 20
    vertices: [bottom_left, left_armpit, left_sleeve_bottom, left_sleeve_top, left_shoulder, right_shoulder, right_sleeve_top, right_sleeve_bottom, right_armpit, bottom_right]
    angle_class: [0, 1, 2, 2, 3, 3, 2, 2, 1, 0]
    length_class: [0, 1, 2, 3, 4, 3, 2, 1, 0, 5]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.58898, 0.05]
      - [5.85542, 0.0935019]
      - [1.54583, 0.0572895]
      - [2.03032, 0.0767659]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.0933843, 0.00594812]
      - [0.102508, 0.00666768]
      - [0.0263238, 0.005]
      - [0.148598, 0.00914876]
      - [0.120101, 0.0155683]
      - [0.119526, 0.0154584]
