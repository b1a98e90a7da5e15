description: >
  The meshes of data/ that docs/table1.md measures, through the shape path (graphs/shape.yaml,
  L = 4 levels, certified Hausdorff bound): one row per scan in out/data/collection.html.
    snakemake -s workflow/Snakefile --config manifest=workflow/data.yaml --cores 2
scans:
  - ../data/blub_triangulated.obj
  - ../data/bunny_closed.obj
  - ../data/bun_zipper.ply
  - ../data/fandisk.obj
  - ../data/demosthenes_lowres.obj
  - ../data/spot_triangulated.obj
graphs:
  shape: ../graphs/shape.yaml
# the cache `patina run graphs/...` uses: a collection reuses what single runs computed
cache: ../graphs/.patina-cache
