# A graph split over three processes (docs/graph-files.md, "A graph split over processes"): a
# counter in `source`, a 1 ms stage and a fault in `work`, a join of both and an order check in
# `sink`. `sink` reads from two parts, so it matches each frame's ticks by the frame's number.
# Run each part as a process of its own, in any order, on one machine or on hosts whose LCM
# reaches each other (lcm.url):
#   graspflow run graphs/split_ticks.yaml --process sink &
#   graspflow run graphs/split_ticks.yaml --process work &
#   graspflow run graphs/split_ticks.yaml --process source
#   graspflow check graphs/split_ticks.yaml      # the parts and the links between them
# Frame 5 fails in `work` (debug.fail_on); `sink` drops it too and says so, every other
# frame arrives there with its own tick, in order.
graph: split_ticks
pipeline: { depth: 4, workers: 2, mode: offline, on_error: drop_frame }
split: { timeout_s: 20 }
stages:
  source: { type: debug.counter, process: source, params: { frames: 200 } }
  work:   { type: debug.busy, process: work, in: { in: source.out }, params: { ms: 1 } }
  fault:  { type: debug.fail_on, process: work, in: { in: work.out }, params: { frames: "5" } }
  join:   { type: debug.join, process: sink, in: { in1: source.out, in2: fault.out } }
  check:  { type: debug.check_order, process: sink, in: { in: join.out }, params: { numbered_ticks: true } }
