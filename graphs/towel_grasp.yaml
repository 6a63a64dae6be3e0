# The whole path of source 000 on the simulated towel: corners, 3-D, grasps (graphs/
# towel_corners.yaml), then grasp.filter (workspace, table, collision with the cloth) and
# act.grasp, which carries out the best feasible grasp with the arm and gripper drivers over
# LCM. Every result is published; lcm-spy decodes every channel (graspflow spy).
#
#   graspflow keygen grasp.key
#   graspflow-arm-driver --key-file grasp.key &
#   graspflow-gripper-driver --key-file grasp.key &
#   graspflow run graphs/towel_grasp.yaml --set act.key_file=grasp.key
graph: towel_grasp
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
lcm: { url: "udpm://239.255.76.67:7667?ttl=0", stats_channel: GRASPFLOW_STATS, stats_hz: 2 }
stages:
  capture:  { type: capture.synthetic_towel, params: { views: 16, step_deg: 12, grip: corner } }
  segment:  { type: segment.chroma_key, in: { image: capture.left } }
  flow:
    type: flow.dis
    in:
      image: { from: capture.left, window: 2 }
      foreground: { from: segment.foreground, window: 2 }
    params: { preset: fast, finest_scale: 0, refinement_iterations: 0 }   # full resolution, unrefined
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
    params: { min_disparity: 64, num_disparities: 128 }
  localize:
    type: localize.plane
    in: { corners: corners.corners, points: stereo.points, rig: capture.rig, image: capture.left }
  grasp:
    type: grasp.corner
    in: { corners: localize.corners, foreground: segment.foreground, image: capture.left, rig: capture.rig }
  filter:
    type: grasp.filter
    in: { grasps: grasp.grasps, points: stereo.points, foreground: segment.foreground, rig: capture.rig }
  act:      { type: act.grasp, in: { grasps: filter.grasps }, params: { key_file: grasp.key } }
  publish_corners:  { type: publish.lcm, in: { in: corners.corners }, params: { channel: GRASPFLOW_CORNERS2D } }
  publish_corners3d: { type: publish.lcm, in: { in: localize.corners }, params: { channel: GRASPFLOW_CORNERS3D } }
  publish_plan:     { type: publish.lcm, in: { in: filter.grasps }, params: { channel: GRASPFLOW_GRASP_PLAN } }
