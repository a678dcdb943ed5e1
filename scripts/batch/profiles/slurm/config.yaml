# Slurm: snakemake ... --profile scripts/batch/profiles/slurm
# Each survey is one sbatch job (Snakemake's built-in --slurm executor) with
# --cpus-per-task = config threads, --mem = mem_mb, -t = runtime_min; the merge
# runs on the submitting host. Give your account and partition on the command
# line (--default-resources slurm_account=ACCOUNT slurm_partition=PARTITION) or
# uncomment them below. The output folder must be on a filesystem the nodes
# share, and forestinv must be installed at the same path on them.
slurm: true
jobs: 100                 # at most this many jobs queued at once
# default-resources:
#   - slurm_account=ACCOUNT
#   - slurm_partition=PARTITION
keep-going: true          # one bad survey does not stop the others
rerun-incomplete: true    # a killed job reruns; forestinv resumes from its manifest
latency-wait: 60          # shared filesystems can show a job's outputs late
retries: 1                # a preempted or failed job is resubmitted once and resumes
printshellcmds: true
