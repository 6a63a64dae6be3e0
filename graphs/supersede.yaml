# Stale work superseded (docs/graph-files.md): a 20 ms serial planner behind a 300 frames/s
# camera in real-time mode. With `supersede: true` on its input it plans the newest frame
# ready each time and passes the older ones (the summary counts them "superseded at plan"),
# instead of planning the admitted frames in order while newer ones wait behind them.
#   graspflow run graphs/supersede.yaml --stats-json out/supersede.json
graph: supersede
pipeline: { depth: 4, workers: 2, mode: realtime, on_error: stop }
stages:
  camera: { type: debug.counter, params: { frames: 600, rate: 300 } }
  plan:   { type: debug.busy, in: { in: { from: camera.out, supersede: true } }, params: { ms: 20, serial: true, mode: sleep } }
  check:  { type: debug.check_order, in: { in: plan.out } }
