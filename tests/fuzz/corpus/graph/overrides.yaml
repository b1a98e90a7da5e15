inputs:
  mesh: mesh.ply
nodes:
  load: {type: load-mesh, in: {path: inputs.mesh}}
  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
outputs:
  n.ply: load.mesh
#@overrides
set normals.iterations=3
set load.repair=true
input mesh=mesh.ply
set normals.iterations=1e999
set nope.x=1
