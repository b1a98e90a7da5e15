description: >
  Shape restoration (report section 3.4): normal-CVT, sample regions, spatial-CVT, cleanup,
  extract the coarse mesh, quadrangulate, resample into a Catmull-Clark multiresolution
  surface, and measure it against the scan.
inputs:
  mesh: ../data/bunny_closed.obj
nodes:
  load:    {type: load-mesh, in: {path: inputs.mesh}}
  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
