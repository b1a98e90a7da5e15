description: >
  How the cleanup tolerances and the number of levels trade coarse faces against accuracy:
  3 plane tolerances x 2 level counts on the small bunny and fandisk (12 variants; the
  segmentation upstream of cleanup is computed once per mesh and reused from the cache).
inputs:
  mesh: bunny_small.obj
nodes:
  load:     {type: load-mesh, in: {path: inputs.mesh}}
  normals:  {type: smooth-normals, in: {mesh: load.mesh}}
  features: {type: detect-features, in: {mesh: load.mesh}}
  pn:       {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals, constraints: features.constraints}}
  samples:  {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition, constraints: features.constraints}}
  ps:       {type: spatial-cvt, in: {mesh: load.mesh, generators: samples.generators, partition: pn.partition, constraints: features.constraints}}
  clean:    {type: cleanup, in: {mesh: load.mesh, partition: ps.partition, constraints: features.constraints}}
  coarse:   {type: extract, in: {mesh: load.mesh, partition: clean.partition, constraints: features.constraints}}
  quads:    {type: quadrangulate, in: {coarse: coarse.coarse}}
  surface:  {type: resample, in: {mesh: load.mesh, partition: clean.partition, coarse: coarse.coarse, quads: quads.quads}}
  metrics:  {type: metrics, in: {mesh: load.mesh, surface: surface.surface, quads: quads.quads, coarse: coarse.coarse}, params: {samples: 200000}}
sweep:
  inputs:
    mesh: [bunny_small.obj, fandisk.obj]
  params:
    clean.plane_tol_rel: [0.05, 0.08, 0.12]
    surface.levels: [3, 4]
