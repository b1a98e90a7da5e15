nodes:
  a: {type: smooth-normals, in: {mesh: b.mesh}}
  b: {type: smooth-normals, in: {mesh: a.normals}}
