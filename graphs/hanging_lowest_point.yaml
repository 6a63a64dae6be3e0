# A grasp at the lowest point of a towel hanging from one gripper, seen in depth (source 003,
# section 3.3.1): the points in a cone hanging from the grip, 1.5 m long with a 30-degree
# aperture, their lowest point along the vertical, mean shifted, and the plane of least squared
# error around it giving the fingers' closing direction.
#
# Runs on a towel simulated as cloth, held by a corner and turned 8 times by 45 degrees, seen by
# a Kinect-like depth camera (capture.synthetic_towel's depth_camera: the true depth through
# sim/depth_sensor.h's noise, holes and millimetres). For a recording, swap the capture for:
#   capture: { type: capture.rgbd_dir, params: { dir: PATH/TO/RECORDING } }
#
#   graspflow run graphs/hanging_lowest_point.yaml     # the cone's mask and the grasp drawn in out/hanging_lowest_point/
#   graspflow run graphs/hanging_lowest_point.yaml --set segment.debug_dir= --set lowest.debug_dir=   # no pictures
graph: hanging_lowest_point
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  capture: { type: capture.synthetic_towel, params: { views: 8, step_deg: 45, grip: corner, depth_camera: true } }
  segment:
    type: segment.depth_cone
    in: { depth: capture.depth, info: capture.info }
    params: { debug_dir: out/hanging_lowest_point }
  lowest:
    type: grasp.lowest_point
    in: { depth: capture.depth, foreground: segment.foreground }
    params: { debug_dir: out/hanging_lowest_point }
  publish: { type: publish.lcm, in: { in: lowest.grasps }, params: { channel: GRASPFLOW_GRASP_PLAN } }
  # What the run found: a run that plans no grasp fails.
  grasps:  { type: report.results, in: { in: lowest.grasps }, params: { require: true } }
