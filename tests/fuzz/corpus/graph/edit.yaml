# Shape restoration demo (report section 3.2): build the Catmull-Clark multiresolution surface
# of the closed bunny, lift a few coarse control points along their normals, rebuild the
# finer levels with the stored scan detail, and write the finest mesh before and after.
#   patina run graphs/edit.yaml --out out/edit
inputs:
  mesh: bunny_closed.obj
nodes:
  load:     {type: load-mesh, in: {path: inputs.mesh}}
  normals:  {type: smooth-normals, in: {mesh: load.mesh}}
  pn:       {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals}}
  seeds:    {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition}}
  ps:       {type: spatial-cvt, in: {mesh: load.mesh, generators: seeds.generators, partition: pn.partition}}
  clean:    {type: cleanup, in: {mesh: load.mesh, partition: ps.partition}}
  extract:  {type: extract, in: {mesh: load.mesh, partition: clean.partition}}
  quads:    {type: quadrangulate, in: {coarse: extract.coarse}}
  resample: {type: resample, in: {mesh: load.mesh, partition: clean.partition, coarse: extract.coarse, quads: quads.quads},
             params: {levels: 4}}
  lift:     {type: edit, in: {surface: resample.surface},
             params: {level: 0, vertices: [0, 1, 2], normal_offset: 0.05}}
outputs:
  surface.pmr: resample.surface
  finest.obj: resample.finest
  before.ply: lift.before
  after.ply: lift.after
