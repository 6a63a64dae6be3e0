# The eyes of the folding procedure (docs/folding.md): source 000's corner detector on the
# stereo pairs graspflow-world publishes while the procedure turns the hanging towel, then
# grasp.filter in the cell's frame. graspflow-fold runs this graph itself, live, beside the
# procedure; every result is published, and lcm-spy decodes every channel (graspflow spy).
#
#   tools/run-cell --scene pile -- build/graspflow-fold --key-file out/cell/cell.key
graph: fold_corners
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
lcm: { url: "udpm://239.255.76.67:7667?ttl=0", stats_channel: GRASPFLOW_STATS, stats_hz: 2 }
stages:
  # The world's stereo camera: 1632 x 1224, f 1400 px, baseline 0.1 m (docs/world.md). No end:
  # the procedure stops the graph when the trial ends.
  capture:  { type: capture.lcm_stereo, params: { timeout_s: 0, queue: 64 } }
  segment:  { type: segment.chroma_key, in: { image: capture.left } }
  flow:
    type: flow.dis
    in:
      image: { from: capture.left, window: 2 }
      foreground: { from: segment.foreground, window: 2 }
    params: { preset: fast, finest_scale: 0, refinement_iterations: 0 }   # full resolution, unrefined
  # The detector as graphs/towel_corners.yaml has it (tuned in docs/evaluation.md). Corners at
  # the holding gripper are dropped by the procedure, which knows where it holds.
  border:
    type: border.score
    in: { foreground: segment.foreground, flow: flow.flow }
    params: { threshold: 2.25, delta_px: 70, steep_deg: 50 }
  corners:
    type: corners.ransac
    in: { border: border.border, image: capture.left, info: capture.info }
    params: { l_min_px: 80, angle_max_deg: 100 }
  stereo:
    type: stereo.sgbm
    in: { left: capture.left, right: capture.right, rig: capture.rig, corners: corners.corners }
    params: { min_disparity: 64, num_disparities: 128 }
  # The plane fit allows twice the synthetic rig's tolerance: the cell's pair is 1.3 m from the
  # towel, not 1.1 (stereo's depth error grows with the square of the distance), and a corner
  # hanging from a corner curls more than one held by a point; at 4 mm and 10 % no corner of
  # the second search was placed on seed 3.
  localize:
    type: localize.plane
    in: { corners: corners.corners, points: stereo.points, rig: capture.rig, image: capture.left }
    params: { outlier_m: 0.008, max_outlier_fraction: 0.2 }
  grasp:
    type: grasp.corner
    in: { corners: localize.corners, foreground: segment.foreground, image: capture.left, rig: capture.rig }
  # The cell's stereo camera (its left eye) and the arms' reach (docs/world.md); no table under
  # the hanging area, the floor is z = 0.
  filter:
    type: grasp.filter
    in: { grasps: grasp.grasps, points: stereo.points, foreground: segment.foreground, rig: capture.rig }
    params:
      camera_x_m: -0.6
      camera_y_m: 0.05
      camera_z_m: 1.3
      workspace_min_x_m: 0.1
      workspace_max_x_m: 1.1
      workspace_min_y_m: -1.0
      workspace_max_y_m: 1.0
      workspace_min_z_m: 0.3
      workspace_max_z_m: 1.8
      arm: free
  publish_corners:  { type: publish.lcm, in: { in: corners.corners }, params: { channel: GRASPFLOW_CORNERS2D } }
  publish_corners3d: { type: publish.lcm, in: { in: localize.corners }, params: { channel: GRASPFLOW_CORNERS3D } }
  publish_plan:     { type: publish.lcm, in: { in: filter.grasps }, params: { channel: GRASPFLOW_GRASP_PLAN } }
