inputs: {mesh: mesh.ply}
nodes:
  load: {type: load-mesh, in: {path: inputs.mesh}}
  f: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: .nan}}
