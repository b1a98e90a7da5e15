# Variational shape editing (report section 3.2, Figure 1): the Catmull-Clark multiresolution
# surface of the closed bunny, then three control points at the tip of an ear are dragged up and
# back as handles; the 6 rings of control points around them follow by the thin-plate energy,
# the rest stays fixed, and the scanned detail rides along in its local frames.
#   patina run graphs/edit-variational.yaml --out out/edit-variational
# The same edit as an editing session (docs/editing.md):
#   patina edit graphs/edit.yaml --node resample --script graphs/lift-ear.script.yaml --save out/lifted.yaml
inputs:
  mesh: ../data/bunny_closed.obj
nodes:
  load:     {type: load-mesh, in: {path: inputs.mesh}, params: {repair: true}}
  normals:  {type: smooth-normals, in: {mesh: load.mesh}}
  pn:       {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals}}
  seeds:    {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition}}
  ps:       {type: spatial-cvt, in: {mesh: load.mesh, generators: seeds.generators, partition: pn.partition}}
  clean:    {type: cleanup, in: {mesh: load.mesh, partition: ps.partition}}
  extract:  {type: extract, in: {mesh: load.mesh, partition: clean.partition}}
  quads:    {type: quadrangulate, in: {coarse: extract.coarse}}
  resample: {type: resample, in: {mesh: load.mesh, partition: clean.partition, coarse: extract.coarse, quads: quads.quads},
             params: {levels: 4}}
  lift-ear: {type: edit, in: {surface: resample.surface},
             params: {mode: variational, level: 0, vertices: [987, 2289, 4809], roi_rings: 6,
                      displacement: [0, 0.1, -0.06]}}
outputs:
  before.ply: lift-ear.before
  after.ply: lift-ear.after
  lifted.pmr: lift-ear.surface
