# Real-time mode: the source ticks at 300 frames/s, more than the serial 5 ms stage can take.
# Frames that find the pipeline full are dropped at admission and counted; the summary shows
# how many, and the latency stays bounded by the depth.
#   graspflow run graphs/realtime.yaml
graph: realtime
pipeline: { depth: 2, workers: 2, mode: realtime, on_error: stop }
stages:
  camera: { type: debug.counter, params: { frames: 600, rate: 300 } }
  track:  { type: debug.busy, in: { in: camera.out }, params: { ms: 5, serial: true, mode: sleep } }
  check:  { type: debug.check_order, in: { in: track.out } }
