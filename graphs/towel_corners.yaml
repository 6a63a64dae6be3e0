# Towel corner grasp points (source 000, section III, pipelined as in section IV): segment,
# flow both ways, border classification (Eq. 1), RANSAC corners, stereo only for frames with a
# corner, a plane fit per corner, grasps 5 cm in from each accepted tip.
#
# Runs as shipped on a towel simulated as cloth, held by one corner and turned 16 times by 12
# degrees (capture.synthetic_towel). For a recorded or `graspflow synth` sequence, swap the
# capture stage for:
#   capture: { type: capture.stereo_dir, params: { dir: PATH/TO/SEQUENCE } }
#
#   graspflow run graphs/towel_corners.yaml     # the corners drawn over each view go to out/towel_corners/
#   graspflow run graphs/towel_corners.yaml --set corners.debug_dir=    # no pictures
#
# Split over two processes (docs/graph-files.md, "A graph split over processes"): capture and
# the corner search in `perception`, stereo and the grasps in `stereo`. Without --process the
# whole graph runs in one; with it, one part, linked to the other over LCM:
#   graspflow run graphs/towel_corners.yaml --process stereo & graspflow run graphs/towel_corners.yaml --process perception
graph: towel_corners
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  capture:  { type: capture.synthetic_towel, process: perception, params: { views: 16, step_deg: 12, grip: corner } }
  segment:  { type: segment.chroma_key, process: perception, in: { image: capture.left } }
  flow:
    type: flow.dis
    process: perception
    in:
      image: { from: capture.left, window: 2 }
      foreground: { from: segment.foreground, window: 2 }
    params: { preset: fast, finest_scale: 0, refinement_iterations: 0 }   # full resolution, unrefined
  # Tuned for the simulated rig on development sets, precision first (docs/evaluation.md):
  # the paper's values are delta_px 40, threshold 1.7, steep_deg 35, l_min_px 300, angle_max_deg 110; it has
  # no grip radius (corners where the gripper holds the towel, known from the arm, are dropped).
  border:
    type: border.score
    process: perception
    in: { foreground: segment.foreground, flow: flow.flow }
    params: { threshold: 2.25, delta_px: 70, steep_deg: 50 }
  corners:
    type: corners.ransac
    process: perception
    in: { border: border.border, image: capture.left, info: capture.info }
    params: { l_min_px: 80, angle_max_deg: 100, grip_radius_px: 500, debug_dir: out/towel_corners }
  stereo:
    type: stereo.sgbm
    process: stereo
    in: { left: capture.left, right: capture.right, rig: capture.rig, corners: corners.corners }
    params: { min_disparity: 64, num_disparities: 128 }   # the towel is 1 to 1.5 m away
  localize:
    type: localize.plane
    process: stereo
    in: { corners: corners.corners, points: stereo.points, rig: capture.rig, image: capture.left }
  grasp:
    type: grasp.corner
    process: stereo
    in: { corners: localize.corners, foreground: segment.foreground, image: capture.left, rig: capture.rig }
    params: { mode: first }
  # What the run found, said after its figures; a run that finds no corner at all fails.
  found_corners:  { type: report.results, process: perception, in: { in: corners.corners }, params: { require: true } }
  planned_grasps: { type: report.results, process: stereo, in: { in: grasp.grasps } }
