# Local cores: snakemake ... --profile scripts/batch/profiles/local
cores: all
keep-going: true          # one bad survey does not stop the others
rerun-incomplete: true    # a killed job reruns; forestinv resumes from its manifest
printshellcmds: true
