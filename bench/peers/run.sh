#!/usr/bin/env bash
# Peers side by side (issue #24 item 5): PySPH's taylor_green example (EDAC)
# and sphmls's tgv-2d, on one core, one after the other in one invocation.
# See bench/peers/README.md.
set -euo pipefail

usage() {
    cat <<'EOF'
Usage: bench/peers/run.sh [--out DIR] [--core N] [--nx N] [--tf T] [--ale A] [--help]

Times, pinned to one core (taskset) with one thread each, PySPH's
taylor_green example (--scheme edac --nx 50 --re 100 --tf 2) and sphmls's
`verify run tgv-2d` at 50², Re 100, t = 2 (Lagrangian + shifting, the case's
default reading k = 3 + jump damping), and prints one table: particles,
steps, wall time, particle-steps per second and the kinetic-energy error of
each, and the ratios sphmls / PySPH.

Options:
  --out DIR   folder for every output (created; must not exist or be empty).
              Default: a new folder made by mktemp under ${TMPDIR:-/tmp}.
  --core N    the CPU both runs are pinned to (default 0).
  --nx N      particles per axis of both runs (default 50).
  --tf T      end time of both runs (default 2); e.g. --tf 0.1 for a smoke test.
  --ale A     sphmls's transport: lagrangian-shifting (default, the issue's
              reading) or eulerian (the same reading on fixed particles).
  --help      this text.

Environment:
  PEERS_VENV  the Python venv PySPH is installed into (default
              $HOME/.cache/sphmls-peers-venv). Created with `python3 -m venv`
              and `pip install --pre pysph matplotlib` if it has no pysph.
  PYTHON      the Python that creates the venv (default python3).
  VERIFY      a verify binary to use; unset: `cargo build --release -p verify`
              in this clone and its target/release/verify.

PySPH compiles its generated code at its first run (cached under ~/.pysph);
a short warm-up run (--tf 0.01, same arguments otherwise) is made first and
is not timed. Nothing outside --out, PEERS_VENV, PySPH's own ~/.pysph cache
and cargo's target folder is written; nothing is deleted.
EOF
}

out=""
core=0
nx=50
tf=2
re=100
ale=lagrangian-shifting
while [[ $# -gt 0 ]]; do
    case "$1" in
        --out) out="${2:?--out needs a folder}"; shift 2 ;;
        --core) core="${2:?--core needs a CPU number}"; shift 2 ;;
        --nx) nx="${2:?--nx needs a number}"; shift 2 ;;
        --tf) tf="${2:?--tf needs a time}"; shift 2 ;;
        --ale) ale="${2:?--ale needs lagrangian-shifting or eulerian}"; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        *) echo "run.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done

case "$ale" in
    lagrangian-shifting|eulerian) ;;
    *) echo "run.sh: --ale must be lagrangian-shifting or eulerian, not '$ale'" >&2; exit 2 ;;
esac

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${PEERS_VENV:-$HOME/.cache/sphmls-peers-venv}"
python="${PYTHON:-python3}"

for tool in taskset date; do
    command -v "$tool" >/dev/null || { echo "run.sh: '$tool' is not installed" >&2; exit 1; }
done

# The output folder: ours, new or empty; never anything of the user's.
if [[ -z "$out" ]]; then
    out="$(mktemp -d "${TMPDIR:-/tmp}/sphmls-peers.XXXXXX")"
elif [[ -e "$out" ]]; then
    if [[ ! -d "$out" || -n "$(ls -A "$out")" ]]; then
        echo "run.sh: --out $out exists and is not an empty folder; give a new one" >&2
        exit 1
    fi
else
    mkdir -p "$out"
fi
out="$(cd "$out" && pwd)"
echo "outputs under $out"

# PySPH in its own venv outside the clone.
if [[ ! -x "$venv/bin/python" ]]; then
    if [[ -e "$venv" && -n "$(ls -A "$venv")" ]]; then
        echo "run.sh: $venv exists but is not a venv; set PEERS_VENV to a new folder" >&2
        exit 1
    fi
    echo "creating the venv $venv"
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c 'import pysph, matplotlib' 2>/dev/null; then
    echo "installing PySPH into $venv (pip install --pre pysph matplotlib)"
    "$venv/bin/pip" install --quiet --pre pysph matplotlib
fi
pysph_version="$("$venv/bin/python" -c 'import pysph; print(pysph.__version__)')"

# Our harness.
if [[ -n "${VERIFY:-}" ]]; then
    verify="$VERIFY"
else
    echo "building verify (cargo build --release -p verify)"
    (cd "$root" && cargo build --release -p verify)
    target="$(cd "$root" && cargo metadata --format-version 1 --no-deps |
        "$venv/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
    verify="$target/release/verify"
fi
[[ -x "$verify" ]] || { echo "run.sh: no verify binary at $verify" >&2; exit 1; }

pin=(taskset -c "$core" env OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1)
pysph_args=(--scheme edac --nx "$nx" --re "$re")

now() { date +%s.%N; }
elapsed() { "$venv/bin/python" -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.3f}')" "$1" "$2"; }

echo "PySPH $pysph_version: warm-up run (--tf 0.01, not timed; compiles its code on the first run)"
"${pin[@]}" "$venv/bin/python" -m pysph.examples.taylor_green "${pysph_args[@]}" --tf 0.01 \
    -d "$out/pysph-warmup" >"$out/pysph-warmup.log" 2>&1

echo "PySPH: timed run (--tf $tf), load before: $(cut -d' ' -f1-3 /proc/loadavg)"
start="$(now)"
"${pin[@]}" "$venv/bin/python" -m pysph.examples.taylor_green "${pysph_args[@]}" --tf "$tf" \
    -d "$out/pysph" >"$out/pysph.log" 2>&1
pysph_wall="$(elapsed "$start" "$(now)")"
echo "PySPH: ${pysph_wall} s, load after: $(cut -d' ' -f1-3 /proc/loadavg)"

echo "sphmls: timed run ($verify), load before: $(cut -d' ' -f1-3 /proc/loadavg)"
start="$(now)"
status=0
"${pin[@]}" "$verify" run tgv-2d --threads 1 --out "$out/sphmls" \
    --set n="$nx" --set t_end="$tf" --set re="$re" \
    --set ale="$ale" --set degree=3 --set reading=jump-damping \
    >"$out/sphmls.log" 2>&1 || status=$?
sphmls_wall="$(elapsed "$start" "$(now)")"
echo "sphmls: ${sphmls_wall} s (exit status $status: non-zero is a failed gate of the small size or an error; see $out/sphmls.log), load after: $(cut -d' ' -f1-3 /proc/loadavg)"

echo
echo "PySPH $pysph_version, $(uname -m), core $core, nx $nx, Re $re, t_end $tf, sphmls transport $ale"
"$venv/bin/python" "$here/compare.py" --pysph "$out/pysph" --sphmls "$out/sphmls" \
    --pysph-wall "$pysph_wall" --sphmls-wall "$sphmls_wall" --re "$re" | tee "$out/table.md"
