description: >
  The report's Table 1 over the meshes in data/: the shape path with L = 4 levels on each,
  one row per mesh (#F, #CF, Hausdorff as % of the bbox diagonal, volume ratio, shape-number
  and valence summaries). `patina run graphs/table1.yaml` prints the table and writes it to
  out/table1/sweep.{md,csv,json}; docs/table1.md puts it beside the report's numbers.
inputs:
  mesh: bunny_closed.obj
nodes:
  load:     {type: load-mesh, in: {path: inputs.mesh}}
  normals:  {type: smooth-normals, in: {mesh: load.mesh}}
  features: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: 45}}
  pn:       {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals, constraints: features.constraints}}
  samples:  {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition, constraints: features.constraints}}
  ps:       {type: spatial-cvt, in: {mesh: load.mesh, generators: samples.generators, partition: pn.partition, constraints: features.constraints}}
  clean:    {type: cleanup, in: {mesh: load.mesh, partition: ps.partition, constraints: features.constraints}}
  coarse:   {type: extract, in: {mesh: load.mesh, partition: clean.partition, constraints: features.constraints}}
  quads:    {type: quadrangulate, in: {coarse: coarse.coarse}}
  surface:  {type: resample, in: {mesh: load.mesh, partition: clean.partition, coarse: coarse.coarse, quads: quads.quads}, params: {levels: 4}}
  metrics:  {type: metrics, in: {mesh: load.mesh, surface: surface.surface, quads: quads.quads, coarse: coarse.coarse}, params: {samples: 1000000}}
sweep:
  inputs:
    mesh: [blub_triangulated.obj, bunny_closed.obj, bun_zipper.ply,
           fandisk.obj, demosthenes_lowres.obj, spot_triangulated.obj]
  table:
    - [model, inputs.mesh]
    - ["#F", metrics.metrics.input_faces]
    - ["#CF", metrics.metrics.coarse_faces]
    - ["HD (% diag)", metrics.metrics.hausdorff.max_pct_diag]
    - ["HD (% Metro)", metrics.metrics.hausdorff.max_pct_metro]
    - ["mean (% diag)", metrics.metrics.hausdorff.mean_pct_diag]
    - [R_V, metrics.metrics.volume_ratio]
    - ["H_S median", metrics.metrics.shape_stats.median]
    - ["H_S p90", metrics.metrics.shape_stats.p90]
    - ["H_V regular", metrics.metrics.valence_stats.regular_interior_fraction]
    - ["failing regions", clean.report.failing]
  reference:
    title: "The report's Table 1 (4 subdivision levels; HD as % of the bbox diagonal)"
    columns: [model, "#F", "#CF", HD, R_V]
    rows:
      - [heart, 7412, 173, 0.01, 0.9994]
      - [bunny, 71040, 155, 0.02, 0.9981]
      - [woman, 112478, 219, 0.008, 0.9991]
      - [pharaoh, 315462, 71, 0.008, 0.9990]
