# The eyes of the lowest-point trial in the simulated cell (docs/hanging.md, "In the cell"):
# source 003's lowest point (section 3.3.1) on the world's Kinect-like camera level with the
# hanging area, the cone hanging from where the right arm's driver says its tool is, the grasp
# put into the arms' frame and checked against the left arm's reach. `graspflow hanging trial`
# runs this graph itself, live, beside the procedure; every result is published, and lcm-spy
# decodes every channel (graspflow spy).
#
#   tools/run-cell --scene hanging -- build/graspflow hanging trial --key-file out/cell/cell.key
graph: cell_lowest_point
pipeline: { depth: 2, workers: 2, mode: offline, on_error: drop_frame }
lcm: { url: "udpm://239.255.76.67:7667?ttl=0", stats_channel: GRASPFLOW_STATS, stats_hz: 2 }
stages:
  # The cell's hanging_rgbd camera (docs/world.md): 640 x 480, f 525 px, its body at
  # (-0.6, -0.2, 1.0) looking along +x, pitched up 15 degrees; the right arm holds the cloth.
  # No end: the procedure stops the graph when the trial ends.
  capture:
    type: capture.lcm_rgbd
    params:
      color_channel: WORLD_HANGING_RGBD_COLOR
      depth_channel: WORLD_HANGING_RGBD_DEPTH
      timeout_s: 0
      grip_channel: GRASPFLOW_RIGHT_ARM_STATUS
      camera_x_m: -0.6
      camera_y_m: -0.2
      camera_z_m: 1.0
      camera_pitch_deg: -15
  # The robot's vertical in the camera's optical frame: pitched up by 15 degrees, (0, cos 15,
  # -sin 15) (tests/world/cell_test.cc checks it and the mount against the cell). The cone opens
  # 60 degrees, not source 003's 30: a towel held at a random point swings its lowest corner out
  # farther than 15 degrees from the grip's vertical (seed 5: the 30-degree cone cut the corner
  # off, and the grasp went to the lowest cloth left, 4 cm higher; docs/hanging.md).
  segment:
    type: segment.depth_cone
    in: { depth: capture.depth, info: capture.info }
    params: { down: "0,0.965926,-0.258819", aperture_deg: 60 }
  # The left gripper comes from the camera's left (+y in the cell).
  lowest:
    type: grasp.lowest_point
    in: { depth: capture.depth, foreground: segment.foreground }
    params: { from: left, down: "0,0.965926,-0.258819" }
  filter:
    type: grasp.filter
    in: { grasps: lowest.grasps }
    params:
      camera_x_m: -0.6
      camera_y_m: -0.2
      camera_z_m: 1.0
      camera_pitch_deg: -15
      workspace_min_x_m: 0.1
      workspace_max_x_m: 1.1
      workspace_min_y_m: -1.0
      workspace_max_y_m: 1.0
      workspace_min_z_m: 0.3
      workspace_max_z_m: 1.8
      arm: left
  publish_foreground: { type: publish.lcm, in: { in: segment.foreground }, params: { channel: GRASPFLOW_FOREGROUND } }
  publish_plan:       { type: publish.lcm, in: { in: filter.grasps }, params: { channel: GRASPFLOW_GRASP_PLAN } }
