# Grasps at the outline points of a towel hanging from one gripper, seen in depth (source 003,
# section 4.3; docs/hanging.md): its edges and junctions in depth, the junctions that pass the
# four conditions of a fold and the near-horizontal edges, each candidate checked for a
# collision-free grasp of a virtual parallel gripper and ranked by Eq. 7; the grasps published
# over LCM.
#
# Runs as shipped on a towel simulated as cloth, held at a point inside it (so that it hangs in
# folds) and turned 8 times by 45 degrees, through the Kinect-like depth sensor model.
#   graspflow run graphs/hanging_outline.yaml       # pictures of each view's edges, folds and candidates in out/hanging_outline/
#   graspflow run graphs/hanging_outline.yaml --set outline.debug_dir=    # no pictures
graph: hanging_outline
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
stages:
  capture:
    type: capture.synthetic_towel
    params: { views: 8, step_deg: 45, grip: point, grip_u_m: 0.12, grip_v_m: 0.05, depth_camera: true }
  segment: { type: segment.depth_cone, in: { depth: capture.depth, info: capture.info } }
  outline:
    type: grasp.outline
    in: { depth: capture.depth, foreground: segment.foreground, info: capture.info }
    params: { debug_dir: out/hanging_outline }
  publish: { type: publish.lcm, in: { in: outline.grasps }, params: { channel: GRASPFLOW_GRASP_PLAN } }
  # What the run found: the candidates checked per view, feasible or why not.
  grasps:  { type: report.results, in: { in: outline.grasps } }
