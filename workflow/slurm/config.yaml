# Snakemake profile: every `patina run` job of workflow/Snakefile as a Slurm batch job
# (Snakemake's own Slurm executor: sbatch with the job's threads, mem_mb and runtime, then
# srun inside the allocation), at most `jobs` at a time. The collection table is made on the
# submitting machine (a local rule). All jobs share the manifest's cache folder: put it on
# storage every node mounts (docs/collections.md, "On a cluster").
#   snakemake -s workflow/Snakefile --config manifest=COLLECTION.yaml --profile workflow/slurm
slurm: true
jobs: 2
# Job states are polled once a second (Snakemake 7 turns any value above 1 into one poll every
# 33 s); on a large cluster lower it, e.g. 0.1. Slurm accounting (slurmdbd) is optional:
# without it the executor asks scontrol.
max-status-checks-per-second: 1
# a job Slurm kills (memory or time limit) must not stop the others; it runs again next time
keep-going: true
# shared file systems may show a finished job's files late
latency-wait: 30
# a partition or an account your site needs: --default-resources slurm_partition=NAME slurm_account=NAME
printshellcmds: false
