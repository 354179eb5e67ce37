#!/bin/bash
# One GPU call (docs/campaigns.md, "One GPU call"): the engine benchmark, then a campaign with the
# time that is left, its results under $OUT/results.
#   bash scripts/gpu_call.sh LIMIT_S CAMPAIGN.toml [BENCH_S]
# LIMIT_S: the call's own limit less a margin [s]; BENCH_S: seconds for each benchmark run (0: none).
# Carries: .whl/warp-1.19.0 (Warp, CUDA only) and .whl/extra (the wheels of trimesh, manifold3d,
# fluids, and a file `commit` with `git rev-parse --short HEAD` of the tree sent).
LIMIT=$1; CAMPAIGN=$2; BENCH_S=${3:-75}; start=$(date +%s)
source .whl/warp-1.19.0/install.sh || exit
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site .whl/extra/*.whl || exit
export PYTHONPATH=$PWD:/tmp/site PYTHONUNBUFFERED=1 PELTON_COMMIT=$(cat .whl/extra/commit 2>/dev/null || echo unknown)
mkdir -p "$OUT/results"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > "$OUT/gpu.txt"
if [ "$BENCH_S" -gt 0 ]; then
  # SPHERIC-2 at 0.4 M (h = 1.73 dp) and at 5 M (h = 2 dp) with both integrators, then at 5 M the
  # leapfrog with the one-pass rows, with and without fast math (each process compiles once)
  for args in "--particles 400000 --hdp 1.73 --integrator leapfrog symplectic" "--particles 5000000 --steps 100 --integrator leapfrog symplectic" \
              "--particles 5000000 --steps 100 --integrator leapfrog --row-masks off --fast-math on off"; do
    timeout "$BENCH_S" python3 -m pelton_app.bench --device cuda $args >> "$OUT/bench.jsonl" 2>> "$OUT/bench.err"
    echo "bench $args done at $(( $(date +%s) - start )) s"
  done
fi
left=$(( LIMIT - ($(date +%s) - start) - 15 ))
echo "campaign gets $left s"; [ "$left" -gt 30 ] || exit 0
timeout -s INT "$left" python3 -m pelton_app.campaign "$CAMPAIGN" --device cuda --results "$OUT/results" --resume-from docs/results 2>&1 | tee "$OUT/campaign.log" | tail -40
echo "total $(( $(date +%s) - start )) s"
