# Fabric classification from tactile signals (source 003, section 2.2.2; docs/tactile.md):
# capture.tactile replays BioTac recordings (or listens for graspflow_msgs.tactile_t on LCM),
# classify.fabric votes with a model from `graspflow tactile train`, and each verdict goes out
# on GRASPFLOW_FABRIC as a graspflow_msgs.fabric_class_t.
#
#   graspflow tactile train --data ../shared/data/biotac-slide --out out/tactile/model.yml
#   graspflow run graphs/fabric.yaml
#   graspflow run graphs/fabric.yaml --set capture.data= --set capture.channel=GRASPFLOW_GRIPPER_TACTILE  # live
graph: fabric
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
stages:
  capture:  { type: capture.tactile, params: { data: ../shared/data/biotac-slide, materials: "1,2,3,6,11" } }
  classify: { type: classify.fabric, in: { tactile: capture.tactile }, params: { model: out/tactile/model.yml } }
  publish:  { type: publish.lcm, in: { in: classify.fabric }, params: { channel: GRASPFLOW_FABRIC } }
  fabrics:  { type: report.results, in: { in: classify.fabric }, params: { require: true, max_lines: 10 } }
