# A real cloth held by a real robot in front of a cluttered lab, no green screen: the left
# camera of a ZED2i (2208x1242, H.265, 15 frames/s) from the ICRA 2024 Cloth Competition
# (../shared/data/real-hanging-cloth/README in ../shared/data/README.md).
#
# segment.background learns the room from frames 60 to 220, in which nothing hangs in front of
# the shelves (the cloth lies on the table), then segments the cloth below the grip from frame
# 560, where it hangs free from the left gripper, to the end (968). One camera: no depth, so no
# 3-D grasp; docs/real-cameras.md says what it finds and what it cannot.
#
#   graspflow run graphs/real_hanging_cloth.yaml     # masks drawn over each view go to out/real_hanging_cloth/
graph: real_hanging_cloth
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  capture:
    type: capture.video
    params:
      path: ../shared/data/real-hanging-cloth/episode.mp4
      start_frame: 60
      grips: graphs/real_hanging_cloth.grips
  segment:
    type: segment.background
    in: { image: capture.left, info: capture.info }
    params: { learn_frames: 17, learn_every: 10, threshold: 25, debug_dir: out/real_hanging_cloth }
  # What the run found: a run that segments nothing fails.
  cloth: { type: report.results, in: { in: segment.foreground }, params: { require: true, max_lines: 5 } }
