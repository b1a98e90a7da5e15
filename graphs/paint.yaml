# Paint restoration (report sections 2.3 / 3.3): the normal partition P_N of a scan, its
# regions merged into few large height-field charts (merge-charts), and the texture atlas of
# those charts, with the scan's texture baked in.
#   patina run graphs/paint.yaml --out out/paint
# writes out/paint/pn.ply (per-face `region`), atlas.obj + atlas.mtl + atlas.png (edit this
# one in any paint program) + atlas_charts.png (chart outlines, keep as a layer) and the
# atlas metrics against the naive baseline. Then run graphs/apply-atlas.yaml.
# For CAD-like models with sharp creases, clip the charts at feature edges: add
#   features: {type: detect-features, in: {mesh: load.mesh}}
# and `constraints: features.constraints` to the inputs of `pn` and `charts`.
inputs:
  mesh: ../data/spot/spot.obj
nodes:
  load:    {type: load-mesh, in: {path: inputs.mesh}, params: {repair: true}}
  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
  pn:
    type: normal-cvt
    in: {mesh: load.mesh, normals: normals.normals}
    params: {max_iterations: 50, min_region_faces: 30, min_region_fraction: 0.005}
  # charts: min_cos here and in the atlas are the same, so the atlas keeps every chart whole
  charts:
    type: merge-charts
    in: {mesh: load.mesh, partition: pn.partition}
    params: {min_cos: 0.05, max_stretch: 1.5}
  atlas:
    type: atlas
    in: {mesh: load.mesh, partition: charts.partition}
    params: {width: 2048, height: 2048, min_cos: 0.05}
  atlas_metrics: {type: atlas-metrics, in: {mesh: load.mesh, atlas: atlas.atlas}}
outputs:
  pn.ply: pn.partition
  atlas.obj: atlas.atlas
  atlas-metrics.json: atlas_metrics.metrics
