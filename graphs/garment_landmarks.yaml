# The landmarks of garments spread on a table, from above (source 003, section 4.2;
# docs/garments.md): segment.table keeps what does not fit the wooden table's colours,
# garment.landmarks matches the polygonal models of models/garments.yaml to its contour (the
# category by lowest cost), with edge grasps at each landmark (section 3.4), and the landmarks go
# out on GRASPFLOW_GARMENT as graspflow_msgs.garment_landmarks_t.
#
#   graspflow run graphs/garment_landmarks.yaml                        # the four shipped images
#   graspflow run graphs/garment_landmarks.yaml --set capture.dir=out/garments/test/images
#   graspflow run graphs/garment_landmarks.yaml --set landmarks.debug_dir=out/garment_pictures
graph: garment_landmarks
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
stages:
  capture:   { type: capture.image_dir, params: { dir: tests/data/spread_garments/images } }
  segment:   { type: segment.table, in: { image: capture.image } }
  landmarks: { type: garment.landmarks, in: { foreground: segment.foreground },
               params: { models: models/garments.yaml, metres_per_px: 0.0009 } }
  publish:   { type: publish.lcm, in: { in: landmarks.landmarks }, params: { channel: GRASPFLOW_GARMENT } }
  garments:  { type: report.results, in: { in: landmarks.landmarks }, params: { require: true, max_lines: 10 } }
