# towel_corners.yaml with the true optical flow in place of DIS: an ablation of border
# classification (source 000, section III-B). Every cloth point is tracked exactly, with
# confidence 1 where the previous view saw it and 0 where it did not, so what Eq. 1 still
# misses is the cue's, not the flow's (docs/evaluation.md). Needs a data set written with
# `graspflow synth --flow-truth`; every other stage and parameter is towel_corners.yaml's
# (tests/cli checks that they agree).
#
#   graspflow synth --out data --towels 12 --seed 7 --flow-truth
#   graspflow eval --graph graphs/towel_corners_flow_truth.yaml --dataset data --train-fraction 0
graph: towel_corners_flow_truth
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  capture:  { type: capture.stereo_dir, params: { dir: data/towel_000_trial_0 } }   # eval sets the dir
  segment:  { type: segment.chroma_key, in: { image: capture.left } }
  flow:     { type: flow.truth, in: { image: { from: capture.left, window: 2 } } }
  # Tuned for the simulated rig on development sets, precision first (docs/evaluation.md):
  # the paper's values are delta_px 40, threshold 1.7, steep_deg 35, l_min_px 300, angle_max_deg 110; it has
  # no grip radius (corners where the gripper holds the towel, known from the arm, are dropped).
  border:
    type: border.score
    in: { foreground: segment.foreground, flow: flow.flow }
    params: { threshold: 2.25, delta_px: 70, steep_deg: 50 }
  corners:
    type: corners.ransac
    in: { border: border.border, image: capture.left, info: capture.info }
    params: { l_min_px: 80, angle_max_deg: 100, grip_radius_px: 500 }
  stereo:
    type: stereo.sgbm
    in: { left: capture.left, right: capture.right, rig: capture.rig, corners: corners.corners }
    params: { min_disparity: 64, num_disparities: 128 }   # the towel is 1 to 1.5 m away
  localize:
    type: localize.plane
    in: { corners: corners.corners, points: stereo.points, rig: capture.rig, image: capture.left }
  grasp:
    type: grasp.corner
    in: { corners: localize.corners, foreground: segment.foreground, image: capture.left, rig: capture.rig }
    params: { mode: first }
