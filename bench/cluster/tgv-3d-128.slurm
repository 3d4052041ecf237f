#!/bin/bash
# The paper's 128³ Taylor-Green vortex (2.1 M particles) on a Slurm cluster:
#   sbatch bench/cluster/tgv-3d-128.slurm            (from the repository root)
#
# NOT YET DISTRIBUTED (issue 25): `verify` itself does not run on ranks. Under
# srun every rank would run the whole case alone, so this script starts ONE
# task on ONE node with all its cores as threads (--threads), checkpoints it
# and resubmits itself to resume where the time limit cut it. What verify
# would need to run this on N nodes (then: --nodes=N, --ntasks-per-node=1,
# srun, --threads = cores per node):
#   - a Ranks argument through the harness (feature `mpi` of verify; MpiRanks
#     from mpi::initialize()), and the cases building RankSimulation instead
#     of Simulation;
#   - its diagnostics (Ek, enstrophy, dissipation, spectra) as reductions over
#     the owned particles, its gates and reports on rank 0 only;
#   - output as one .pvtu with a piece per rank, and checkpoints gathered on
#     rank 0 (RankSimulation::checkpoint, already there) written by rank 0,
#     and resumed on any number of ranks (RankSimulation::resume).
# bench/README.md ("Issue #25") models what the distributed run would take
# on 8 to 64 nodes.
#
#SBATCH --job-name=tgv-3d-128
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=64
# 66 GB at 128³ with the default k = 3 reading (31.6 KB a particle,
# bench/README.md, issue #24 item 2), and room for the harness.
#SBATCH --mem=128G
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
    echo "$VERIFY missing: build it first (cargo build --release -p verify)" >&2
    exit 1
fi

# Resubmit before the limit; the checkpoints under $OUT carry the run on.
trap 'echo "time limit near: resubmitting"; sbatch "$0"' USR1

resume=()
if [ -d "$OUT" ]; then
    resume=(--resume "$OUT")
fi

"$VERIFY" run tgv-3d --size paper --set n=128 \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --checkpoint-every "$CHECKPOINT_EVERY" \
    --out "$OUT" "${resume[@]}" &
wait $!
