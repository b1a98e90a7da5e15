# An editing session for `patina edit graphs/edit.yaml --node resample --script graphs/lift-ear.script.yaml`
# (docs/editing.md): pick the three control points at the tip of an ear, let 6 rings around them
# follow, drag them up and back in 8 updates, try a rotation, undo it, and save the graph.
steps:
  - roi: {rings: 6}
  - pick: {level: 0, handles: [987, 2289, 4809]}
  - drag: {translate: [0, 0.1, -0.06], updates: 8}
  - screenshot: lifted
  - drag: {rotate_axis: [1, 0, 0], rotate_deg: -20, updates: 4}
  - undo
