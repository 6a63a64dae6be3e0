# Rigid objects mixed with towels, found as rotated boxes (source 004, section III-B;
# docs/mixed-piles.md): capture.rgbd_dir reads RGB-D images of a pile from above,
# detect.rotated_boxes runs the shipped detector (models/mixed_detector.pt, trained by
# graspflow detector train with L_GRIoU), and the boxes go out on GRASPFLOW_MIXED_BOXES as
# graspflow_msgs.rotated_boxes_t.
#
#   graspflow run graphs/mixed_pile_detect.yaml                              # the four shipped piles
#   graspflow run graphs/mixed_pile_detect.yaml --set capture.dir=out/piles/test
#   graspflow run graphs/mixed_pile_detect.yaml --set detect.debug_dir=out/mixed_pictures
graph: mixed_pile_detect
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
stages:
  capture: { type: capture.rgbd_dir, params: { dir: tests/data/mixed_piles } }
  detect:  { type: detect.rotated_boxes, in: { image: capture.left, depth: capture.depth },
             params: { model: models/mixed_detector.pt, score_threshold: 0.25 } }
  publish: { type: publish.lcm, in: { in: detect.boxes }, params: { channel: GRASPFLOW_MIXED_BOXES } }
  objects: { type: report.results, in: { in: detect.boxes }, params: { require: true, max_lines: 10 } }
