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
    length_class: [0, 1, 2, 3, 4, 5, 4, 3, 2, 1]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.58257, 0.05]
      - [5.04017, 0.190919]
      - [1.80853, 0.120111]
      - [2.32657, 0.0981503]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.144957, 0.0129036]
      - [0.108844, 0.0680793]
      - [0.0887922, 0.0572861]
      - [0.0669782, 0.0256812]
      - [0.103981, 0.0732445]
      - [0.0910353, 0.00812715]
  - category: long_sleeved_shirt
    contour_points: 20
    vertices: [bottom_left, left_armpit, left_sleeve_bottom, left_sleeve_top, left_shoulder, right_shoulder, right_sleeve_top, right_sleeve_bottom, right_armpit, bottom_right]
    angle_class: [0, 1, 2, 2, 3, 3, 2, 2, 1, 0]
    length_class: [0, 1, 2, 3, 4, 5, 4, 3, 2, 1]
    angles:  # inner angle, radians: mean, standard deviation
      - [1.57802, 0.05]
      - [5.84681, 0.0916538]
      - [1.55229, 0.05]
      - [2.03696, 0.0776987]
    lengths:  # edge over perimeter: mean, standard deviation
      - [0.0919981, 0.00569602]
      - [0.111703, 0.014808]
      - [0.0589826, 0.0335844]
      - [0.12626, 0.0244842]
      - [0.0732576, 0.0489802]
      - [0.149297, 0.00927352]
