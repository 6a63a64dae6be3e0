# Error policy drop_frame: the stage fails on every 10th frame; each failure is reported on
# stderr with the stage and frame, counted as failed, and the run goes on (exit 0).
# Change on_error to stop and the run drains and exits 1 at frame 0.
#   graspflow run graphs/drop_frames.yaml
graph: drop_frames
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
stages:
  source: { type: debug.counter, params: { frames: 100 } }
  flaky:  { type: debug.fail_on, in: { in: source.out }, params: { every: 10 } }
  work:   { type: debug.busy, in: { in: flaky.out }, params: { ms: 0.5, jitter_ms: 1 } }
  check:  { type: debug.check_order, in: { in: { from: work.out, capacity: 2, policy: block } } }
