# Paint path up to the normal partition P_N (report, section 3; DESIGN.md section 4).
#   patina run graphs/paint.yaml --out out/
#   patina export graphs/paint.yaml --node pn.partition pn.ply   # per-face `region` property
# For CAD-like models with sharp creases, clip the regions at feature edges: uncomment
# `features` and the `constraints` input of `pn`.
inputs:
  mesh: ../data/bunny_closed.obj
nodes:
  load:    {type: load-mesh, in: {path: inputs.mesh}}
  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
  # features: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: 45}}
  pn:
    type: normal-cvt
    in: {mesh: load.mesh, normals: normals.normals}   # , constraints: features.constraints
    params: {max_iterations: 50, min_region_faces: 30, min_region_fraction: 0.005}
outputs:
  pn.ply: pn.partition
