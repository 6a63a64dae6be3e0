# The corner detector of graphs/towel_corners.yaml on images recorded by lcm-logger (or sent
# live by a camera process): capture.lcm reads graspflow_msgs.image_t on GRASPFLOW_IMAGE_LEFT,
# and the corners go out on GRASPFLOW_CORNERS2D_REPLAY. docs/lcm.md, "Recording and replaying".
#
#   graspflow run graphs/replay_corners.yaml --set capture.log=run.lcmlog
#   graspflow run graphs/replay_corners.yaml --set capture.log= --set capture.timeout_s=30   # live
graph: replay_corners
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
stages:
  capture:  { type: capture.lcm, params: { channel: GRASPFLOW_IMAGE_LEFT, log: run.lcmlog } }
  segment:  { type: segment.chroma_key, in: { image: capture.image } }
  flow:
    type: flow.dis
    in:
      image: { from: capture.image, window: 2 }
      foreground: { from: segment.foreground, window: 2 }
    params: { preset: fast, finest_scale: 0, refinement_iterations: 0 }
  # As graphs/towel_corners.yaml (tuned for the simulated rig; docs/evaluation.md), less the
  # grip radius: a recording does not say where the gripper holds the cloth. A test keeps the
  # two the same (tests/stages/towel_corners_test.cc).
  border:
    type: border.score
    in: { foreground: segment.foreground, flow: flow.flow }
    params: { threshold: 2.25, delta_px: 70, steep_deg: 50 }
  corners:
    type: corners.ransac
    in: { border: border.border, image: capture.image }
    params: { l_min_px: 80, angle_max_deg: 100 }
  publish:  { type: publish.lcm, in: { in: corners.corners }, params: { channel: GRASPFLOW_CORNERS2D_REPLAY } }
