#!/bin/bash
# The paper's 128³ Taylor-Green vortex (2.1 M particles) on a Slurm cluster:
#   sbatch bench/cluster/tgv-3d-128.slurm            (from the repository root)
#
# One MPI rank per node (srun), each with the node's cores as threads
# (--threads): `verify` built with the feature `mpi` cuts the particles over
# the ranks (issue 25), rank 0 writes the report, the checkpoints (gathered
# on rank 0, in the single-process format, so a resume may use another
# number of nodes) and the .pvtu index of each ParaView output (every rank
# its own .vtu piece). The job resubmits itself before its time limit and
# the next one resumes from the last checkpoint. bench/README.md ("Issue
# #25") models the run on 8 to 64 nodes. Build first, on the cluster:
#   cargo build --release -p verify --features mpi
# (MPICH or another MPI with its development files; rsmpi needs libclang.)
#
#SBATCH --job-name=tgv-3d-128
#SBATCH --nodes=8
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=64
# 66 GB at 128³ with the default k = 3 reading (31.6 KB a particle,
# bench/README.md, issue #24 item 2) over the nodes, plus on each the whole
# initial cloud (every rank builds it once) and the halo.
#SBATCH --mem=32G
#SBATCH --time=24:00:00
#SBATCH --output=tgv-3d-128-%j.log
# The signal 10 minutes before the limit lets the checkpoint of the last
# interval stand; the next job resumes from it.
#SBATCH --signal=B:USR1@600

set -euo pipefail

OUT=${OUT:-reports-tgv-3d-128}
VERIFY=${VERIFY:-target/release/verify}
# Simulated time between checkpoints: a few hours of wall time at 128³.
CHECKPOINT_EVERY=${CHECKPOINT_EVERY:-0.5}

if [ ! -x "$VERIFY" ]; then
    echo "$VERIFY missing: build it first (cargo build --release -p verify --features mpi)" >&2
    exit 1
fi

# Resubmit before the limit; the checkpoints under $OUT carry the run on.
trap 'echo "time limit near: resubmitting"; sbatch "$0"' USR1

resume=()
if [ -d "$OUT" ]; then
    resume=(--resume "$OUT")
fi

srun "$VERIFY" run tgv-3d --size paper --set n=128 \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --checkpoint-every "$CHECKPOINT_EVERY" \
    --out "$OUT" "${resume[@]}" &
wait $!
