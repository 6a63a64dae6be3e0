# A camera process: the simulated towel of graphs/towel_corners.yaml, its left image sent on
# GRASPFLOW_IMAGE_LEFT as graspflow_msgs.image_t, for a graph in another process to read with
# capture.lcm (graphs/replay_corners.yaml, live). Each message carries the frame's provenance
# (docs/lcm.md, "Provenance"), which the reading graph continues; `graspflow trace` lays both
# processes' traces on one clock (docs/cli.md).
#
#   graspflow run graphs/replay_corners.yaml --set capture.log= --trace perception.json &
#   graspflow run graphs/camera.yaml --trace camera.json
#   graspflow trace camera.json perception.json --out both.json
graph: camera
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  capture:  { type: capture.synthetic_towel, params: { views: 16, step_deg: 12, grip: corner } }
  publish:  { type: publish.lcm, in: { in: capture.left }, params: { channel: GRASPFLOW_IMAGE_LEFT, encoding: png } }
