#!/usr/bin/env bash
# Renders one frame on a Slurm cluster: an array of render nodes, each
# taking its share of the frame's deterministic sample sequence, then one
# merge. Submit with:   sbatch examples/slurm-frame.sh
# Nothing here is lensbench-specific scheduling: only --samples and merge.
#SBATCH --job-name=lensbench-frame
#SBATCH --array=0-15
#SBATCH --cpus-per-task=16
#SBATCH --output=parts/%x-%a.log
set -euo pipefail

SPP=${SPP:-4096}          # samples per pixel of the whole frame
PARTS=16                  # must match --array above
LENS=${LENS:-dgauss-50mm} # a shipped lens id or a lens file
OUT=${OUT:-frame.exr}

mkdir -p parts
per=$(( (SPP + PARTS - 1) / PARTS ))
first=$(( SLURM_ARRAY_TASK_ID * per ))
last=$(( first + per < SPP ? first + per : SPP ))
[ "$first" -lt "$SPP" ] || exit 0   # more tasks than samples

# Every node renders the same shot (lens, scene, size, seed); only the
# sample range differs. --device auto uses the node's GPU when it has one.
lensbench render --lens "$LENS" --width 3840 --device auto \
  --samples "$first..$last" --out "parts/part-$SLURM_ARRAY_TASK_ID.exr"

# The last task to finish is not known in advance: merge in a dependent
# job instead, e.g. after submitting this array as $ARRAY_ID:
#   sbatch --dependency=afterok:$ARRAY_ID --wrap "lensbench merge parts/part-*.exr --out $OUT"
