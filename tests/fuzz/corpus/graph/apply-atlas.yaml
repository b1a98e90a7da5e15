# Paint restoration, part 2: put an edited atlas image back on the model.
#   patina run graphs/apply-atlas.yaml --input edited=out/paint/atlas.png --out out/restored
# The atlas is recomputed from the same mesh and parameters as graphs/paint.yaml (a
# cache hit after that graph ran), so the edited image lines up with it texel for texel.
# Writes restored.obj + .mtl + image (the edited one), restored.ply with per-vertex colors
# resampled from it, and changes.json: which charts changed and by how much.
inputs:
  mesh: spot_triangulated.obj
  edited: ../out/paint/atlas.png
nodes:
  load:    {type: load-mesh, in: {path: inputs.mesh}, params: {texture: spot_texture.png}}
  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}
  pn:
    type: normal-cvt
    in: {mesh: load.mesh, normals: normals.normals}
    params: {max_iterations: 50, min_region_faces: 30, min_region_fraction: 0.005}
  atlas:   {type: atlas, in: {mesh: load.mesh, partition: pn.partition}, params: {width: 2048, height: 2048}}
  apply:   {type: apply-atlas, in: {atlas: atlas.atlas, image: inputs.edited}}
outputs:
  restored.obj: apply.atlas
  restored.ply: apply.mesh
  changes.json: apply.changes
