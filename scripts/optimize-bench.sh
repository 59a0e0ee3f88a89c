#!/usr/bin/env bash
# The optimiser's benchmark beside the established tool's, one after the
# other on one core (docs/speed.md, "Optimisation"): lensbench's criterion
# bench (merit evaluations and time to converge, double Gauss and the
# shared triplet), then optiland 0.6.3 on the same two problems. Needs
#   python3 -m venv /work/optiland-venv && /work/optiland-venv/bin/pip install optiland==0.6.3
# (OPTILAND_PYTHON picks another interpreter). Prints JSON lines to stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
py=${OPTILAND_PYTHON:-/work/optiland-venv/bin/python}
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 RAYON_NUM_THREADS=1
if [ -z "${SKIP_CRITERION:-}" ]; then
  cargo bench --bench optimize -- --noplot 2>&1 | grep -E "^optimize|time:"
fi
for run in "benches/data/dgauss-50mm-problem.zmx --vary-radii 1,2,3,4,5,7,8,9,10,11 --vary-thickness 11 --target ${DGAUSS_TARGET:-0.041}" \
           "tests/data/optimize/triplet-start.zmx --vary-radii all --vary-thickness 2,4,6 --target ${TRIPLET_TARGET:-0.1331}"; do
  set -- $run
  "$py" scripts/optiland_bench.py "$@" --efl 50 --evals-only 20 | python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps({k: d[k] for k in ("lens","evaluations_per_second","seconds_per_evaluation","merit_start")}))'
  [ -n "${EVALS_ONLY:-}" ] && continue
  "$py" scripts/optiland_bench.py "$@" --efl 50 --max-evals "${MAX_EVALS:-1000}" --max-seconds "${MAX_SECONDS:-900}" \
    | python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps({k: d.get(k) for k in ("lens","merit_final","best_merit_seen","evaluations","seconds","to_target","message","scipy")}))'
done
