a: &a [1, 2, *a]
nodes: {x: &n {type: load-mesh, in: *n}}
