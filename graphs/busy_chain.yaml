# A chain of eight 1 ms stages behind a counter, at depth 4 on two workers: the engine's own
# throughput demo and the graph behind the depth-sweep benchmark (bench/engine_bench).
#   graspflow run graphs/busy_chain.yaml
#   graspflow run graphs/busy_chain.yaml --depth 1      # compare
graph: busy_chain
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  source: { type: debug.counter, params: { frames: 500 } }
  work1:  { type: debug.busy, in: { in: source.out }, params: { ms: 1 } }
  work2:  { type: debug.busy, in: { in: work1.out }, params: { ms: 1 } }
  work3:  { type: debug.busy, in: { in: work2.out }, params: { ms: 1 } }
  work4:  { type: debug.busy, in: { in: work3.out }, params: { ms: 1 } }
  work5:  { type: debug.busy, in: { in: work4.out }, params: { ms: 1 } }
  work6:  { type: debug.busy, in: { in: work5.out }, params: { ms: 1 } }
  work7:  { type: debug.busy, in: { in: work6.out }, params: { ms: 1 } }
  work8:  { type: debug.busy, in: { in: work7.out }, params: { ms: 1 } }
  check:  { type: debug.check_order, in: { in: work8.out }, params: { consecutive: true } }
