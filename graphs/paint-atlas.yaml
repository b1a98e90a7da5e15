# Paint restoration, part 1 (report sections 2.3 / 3.3): the texture atlas of a scan.
#   patina run graphs/paint-atlas.yaml --out out/paint
# writes out/paint/atlas.obj + atlas.mtl + atlas.png (edit this one) + atlas_charts.png
# (chart outlines, keep as a layer) and the atlas metrics against the naive baseline.
# Then retouch out/paint/atlas.png in any paint program and run graphs/apply-atlas.yaml.
# (Once graphs/paint.yaml exists, its load..P_N part is this file's; the atlas nodes append.)
inputs:
  mesh: ../data/spot_triangulated.obj
nodes:
  load:    {type: load-mesh, in: {path: inputs.mesh}, params: {texture: spot_texture.png}}
  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
  pn:      {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals}}
  atlas:   {type: atlas, in: {mesh: load.mesh, partition: pn.partition}, params: {width: 2048, height: 2048}}
  atlas_metrics: {type: atlas-metrics, in: {mesh: load.mesh, atlas: atlas.atlas}}
outputs:
  atlas.obj: atlas.atlas
  atlas-metrics.json: atlas_metrics.metrics
