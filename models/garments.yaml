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
      - [0.298036, 0.0250785]
      - [0.20183, 0.0250045]
  - category: trousers
    contour_points: 14
    vertices: [left_waist, right_waist, right_leg_outer, right_leg_inner, crotch, left_leg_inner, left_leg_outer]
    angle_class: [0, 0, 1, 2, 3, 2, 1]
    length_class: [0, 1, 2, 3, 3, 2, 1]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.60879, 0.05]
      - [1.53109, 0.05]
      - [1.71819, 0.05]
      - [5.99182, 0.0887645]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.130813, 0.0162623]
      - [0.231494, 0.0106502]
      - [0.0522933, 0.0100065]
      - [0.150711, 0.00850141]
  - category: short_sleeved_shirt
    contour_points: 20
    vertices: [bottom_left, left_armpit, left_sleeve_bottom, left_sleeve_top, left_shoulder, right_shoulder, right_sleeve_top, right_sleeve_bottom, right_armpit, bottom_right]
    angle_class: [0, 1, 2, 2, 3, 3, 2, 2, 1, 0]
    length_class: [0, 1, 2, 3, 4, 3, 2, 1, 0, 5]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.58257, 0.05]
      - [5.04017, 0.190919]
      - [1.80853, 0.120111]
      - [2.32657, 0.0981503]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.144883, 0.0127936]
      - [0.0432213, 0.0103347]
      - [0.0327695, 0.005]
      - [0.0908683, 0.00809061]
      - [0.175198, 0.0201202]
      - [0.174501, 0.0200878]
  - category: long_sleeved_shirt
    contour_points: 20
    vertices: [bottom_left, left_armpit, left_sleeve_bottom, left_sleeve_top, left_shoulder, right_shoulder, right_sleeve_top, right_sleeve_bottom, right_armpit, bottom_right]
    angle_class: [0, 1, 2, 2, 3, 3, 2, 2, 1, 0]
    length_class: [0, 1, 2, 3, 4, 3, 2, 1, 0, 5]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.57802, 0.05]
      - [5.84681, 0.0916538]
      - [1.55229, 0.05]
      - [2.03696, 0.0776987]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.0919784, 0.00556649]
      - [0.103341, 0.00676315]
      - [0.0260301, 0.005]
      - [0.149238, 0.00921525]
      - [0.120462, 0.0159914]
      - [0.120062, 0.0159522]
