description: >
  Shape restoration (report section 3.4): normal-CVT, sample regions, spatial-CVT, cleanup,
  extract the coarse mesh M_B, quadrangulate into M_H0, resample into a Catmull-Clark
  multiresolution surface with L = 4 levels, and measure it against the scan (Table 1).
  Cleanup runs with the node defaults (the report's 5 % plane rule, with the scan-noise floors
  and the merge-back of docs/segmentation.md).
inputs:
  mesh: bunny_closed.obj
nodes:
  load:     {type: load-mesh, in: {path: inputs.mesh}}
  normals:  {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
  features: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: 45}}
  pn:       {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals, constraints: features.constraints}}
  samples:  {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition, constraints: features.constraints}}
  ps:       {type: spatial-cvt, in: {mesh: load.mesh, generators: samples.generators, partition: pn.partition, constraints: features.constraints}}
  clean:    {type: cleanup, in: {mesh: load.mesh, partition: ps.partition, constraints: features.constraints}}
  coarse:   {type: extract, in: {mesh: load.mesh, partition: clean.partition, constraints: features.constraints}}
  quads:    {type: quadrangulate, in: {coarse: coarse.coarse}}
  surface:  {type: resample, in: {mesh: load.mesh, partition: clean.partition, coarse: coarse.coarse, quads: quads.quads}, params: {levels: 4}}
  metrics:  {type: metrics, in: {mesh: load.mesh, surface: surface.surface, quads: quads.quads, coarse: coarse.coarse}}
outputs:
  pn.ply: pn.partition
  ps.ply: clean.partition
  coarse.obj: coarse.coarse
  quads.obj: quads.quads
  finest.obj: surface.finest
  surface.pmr: surface.surface
  error.ply: metrics.error
