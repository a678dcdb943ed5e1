#!/usr/bin/env bash
# Runs forestinv over many surveys with the Snakemake workflow in scripts/batch/:
# one `forestinv run` job per survey, then OUT/inventory.csv (every tree, plot_id
# first) and OUT/plots.csv (one row per plot).
#
#   scripts/batch.sh SOURCE OUT [snakemake options...]
#     SOURCE  a folder of survey logs/maps, or a CSV sheet with plot_id,log[,args]
#     OUT     the output folder (created)
#   scripts/batch.sh /data/2026 out/2026 --cores 2
#   scripts/batch.sh plots.csv out/2026 --profile scripts/batch/profiles/slurm \
#       --default-resources slurm_account=forest slurm_partition=cpu
#   scripts/batch.sh plots.csv out/2026 --config threads=4 "run_args=--sensor vlp16"
# Without --cores/--jobs/--profile it uses every local core. FORESTINV=path picks
# the binary (default build/forestinv).
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v snakemake > /dev/null; then
  echo "batch: snakemake is not installed (Debian: apt-get install snakemake; scripts/setup.sh does it)" >&2
  exit 1
fi
source="$(realpath -e "$1")" || { echo "batch: $1: no such file or folder" >&2; exit 1; }
mkdir -p "$2"
out="$(realpath "$2")"
shift 2
forestinv="${FORESTINV:-$here/../build/forestinv}"
[ -x "$forestinv" ] || forestinv="$(command -v forestinv || true)"
if [ -z "$forestinv" ]; then
  echo "batch: no forestinv binary (build it with scripts/setup.sh, or set FORESTINV)" >&2
  exit 1
fi
kind=logs
[ -f "$source" ] && kind=sheet
scheduling=(--cores all)
for a in "$@"; do
  case "$a" in
    --cores|--cores=*|-c|-c*|--jobs|--jobs=*|-j|-j*|--profile|--profile=*|--slurm) scheduling=() ;;
  esac
done
# --config is given last and once: Snakemake takes a later --config over an earlier one.
config=("$kind=$source" "forestinv=$(realpath "$forestinv")")
rest=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--config" ] || [ "$1" = "-C" ]; then
    shift
    while [ $# -gt 0 ] && [[ "$1" != -* ]]; do config+=("$1"); shift; done
  else
    rest+=("$1"); shift
  fi
done
exec snakemake -s "$here/batch/Snakefile" -d "$out" "${scheduling[@]}" "${rest[@]}" --config "${config[@]}"
