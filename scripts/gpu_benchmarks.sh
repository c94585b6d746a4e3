#!/usr/bin/env bash
# The GPU machine's measurements, in one go (docs/performance.md records what it prints):
#   1. the GPU test suite (CPU/GPU agreement),
#   2. the card's FP64 rate and bandwidth (gpu_roofline) and the BCR alone (gpu_bcr_bench),
#   3. `trajopt bench` of the 18-DOF spider and the 35-DOF humanoid at 400, 1000, 4000 and 10000
#      frames on the CPU backend (1, 2 and all cores) and on the CUDA backend, side by side,
#   4. batch throughput: N variants of a shortened spider walk solved in one process on the GPU,
#      against one of them alone (BATCH_N, default 64; BATCH_JOBS, default "4 16": the --jobs
#      values; BATCH_TIMEOUT per batch, default 120 s),
#   5. (STEPS=ncu, not in the default) Nsight Compute's per-kernel summary of one CUDA bench
#      iteration of the humanoid walk at 1000 frames: which kernels take the time, and what bounds them.
#   6. (STEPS=suite, not in the default) the locomotion suite on the GPU: scripts/run_suite.py
#      --device cuda --jobs 4 (the tasks on ../shared's robots are skipped where it is absent), time
#      limit SUITE_TIMEOUT (default 400 s); SUITE_TASKS="configs/suite/spider_*.yaml ..." limits it to
#      those. OUT_DIR/suite_gpu/summary.json (the runs finished within the limit, rewritten after each)
#      is what `scripts/update_results.py --gpu-only --gpu-summary FILE` merges into docs/results.md;
#      suite_gpu.txt is its log. The runs' own folders stay on the machine (few files come back).
#   7. (STEPS=bcr-modes, not in the default) the device BCR's modes side by side (docs/linear-algebra.md):
#      gpu_bcr_bench --profile (factorization time by phase) for explicit-inverse, getrs and our kernel's
#      solves with cuBLAS's pivoted LU and its unpivoted LU (BCR_MODES="SOLVE:LU ..." picks some), and `trajopt bench` of the
#      humanoid at 1000 and 4000 frames on the CUDA backend in each (TRAJOPT_GPU_BCR_SOLVE / _LU; its "resid"
#      column says whether the mode kept the KKT solves accurate).
#
#   scripts/gpu_benchmarks.sh BIN_DIR OUT_DIR [quick]
# BIN_DIR holds trajopt, gpu_tests, gpu_roofline and gpu_bcr_bench (e.g. a device bundle's bin/).
# 'quick' skips the 1- and 2-thread CPU runs and uses 16 batch variants instead of 64.
# Every step has its own time limit (a hung kernel costs that step, not the rest), so that the
# whole quick run fits one 10-minute call of the device tool.
set -uo pipefail
BIN=${1:?usage: gpu_benchmarks.sh BIN_DIR OUT_DIR [quick]}
OUT=${2:?usage: gpu_benchmarks.sh BIN_DIR OUT_DIR [quick]}
QUICK=${3:-}
REPO=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." && pwd -P)
mkdir -p "$OUT"
export TRAJOPT_SOURCE_DIR=$REPO
cd "$REPO"
say() { printf '\n==> %s\n' "$*"; }
CORES=$(nproc)

STEPS=" ${STEPS:-tests roofline bench batch} "  # STEPS="tests bench" runs only those
has() { [[ $STEPS == *" $1 "* ]]; }

if has tests; then
say "GPU tests"
timeout "${GPU_TESTS_TIMEOUT:-200}" "$BIN/gpu_tests" > "$OUT/gpu_tests_full.txt" 2>&1
echo "gpu_tests exit code $?" >> "$OUT/gpu_tests_full.txt"
grep -E '^\[  (FAILED|PASSED|SKIPPED) |tests? ran|exit code|Failure|Expected|Which is|actual' "$OUT/gpu_tests_full.txt" | head -80 | tee "$OUT/gpu_tests.txt"

fi

if has roofline; then
say "roofline and BCR"
timeout 60 "$BIN/gpu_roofline" --json "$OUT/roofline.json" 2>&1 | tee "$OUT/roofline.txt"
[[ -x $BIN/gpu_bcr_bench ]] && timeout 60 "$BIN/gpu_bcr_bench" 2>&1 | tee "$OUT/bcr_bench.txt"

fi

if has bench; then
say "trajopt bench: CPU ($CORES cores) against the GPU"
FRAMES_ARGS=()
for f in ${FRAMES:-400 1000 4000 10000}; do FRAMES_ARGS+=(--frames "$f"); done  # FRAMES="1000 4000" to shorten
THREADS=(--threads "$CORES")
[[ $QUICK == quick ]] || THREADS=(--threads 1 --threads 2 --threads "$CORES")
for task in spider_walk humanoid_walk; do
  timeout "${BENCH_TIMEOUT:-150}" "$BIN/trajopt" -q bench "configs/$task.yaml" --device cuda --device cpu "${FRAMES_ARGS[@]}" \
    "${THREADS[@]}" --iterations 2 --no-sparse --json "$OUT/bench_$task.json" 2>&1 | tee "$OUT/bench_$task.txt"
done

fi

if has batch; then
say "batch throughput on the GPU"
N=64
[[ $QUICK == quick ]] && N=16
N=${BATCH_N:-$N}  # BATCH_N / BATCH_JOBS: the batch size and the --jobs values to time
work=$(mktemp -d)
for ((k = 0; k < N; ++k)); do
  speed=$(awk -v k="$k" -v n="$N" 'BEGIN { printf "%.4f", 0.3 + 0.4 * k / (n - 1) }')
  sed -e "s/^name: .*/name: spider_v$k/" -e "s/velocity: \[0.5, 0, 0\]/velocity: [$speed, 0, 0]/" \
      -e "s#urdf: ../robots/#urdf: $REPO/robots/#" configs/spider_walk.yaml > "$work/v$k.yaml"
  printf 'output: {directory: %s/out/v%d}\n' "$work" "$k" >> "$work/v$k.yaml"
done
common=(--set horizon.duration=2.0 --device cuda)
elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }'; }
start=$(date +%s.%N)
timeout 60 "$BIN/trajopt" -q run "$work/v0.yaml" "${common[@]}" > /dev/null 2>&1
one=$(elapsed "$start")
for jobs in ${BATCH_JOBS:-4 16}; do
  rm -rf "$work/out"
  start=$(date +%s.%N)
  timeout "${BATCH_TIMEOUT:-120}" "$BIN/trajopt" run "$work" "${common[@]}" --jobs "$jobs" 2>&1 | grep -E "batch:|error" | tee -a "$OUT/batch.txt"
  t=$(elapsed "$start")
  echo "batch of $N with --jobs $jobs: $t s; one alone: $one s; $N x one / batch: $(awk -v n="$N" -v o="$one" -v t="$t" 'BEGIN { printf "%.1f", n * o / t }')" | tee -a "$OUT/batch.txt"
done
rm -rf "$work"
fi
if has ncu; then
say "Nsight Compute: kernels of one humanoid iteration at 1000 frames"
if command -v ncu > /dev/null; then
  # --clock-control none: measure the card as it is (the device tool's METHOD.md).
  # The first NCU_LAUNCHES kernels only (the bench's warm-up iteration, the same kernels as a timed
  # one): every profiled kernel is replayed once per section pass, and a whole bench ran past 170 s.
  timeout "${NCU_TIMEOUT:-150}" ncu --clock-control none --print-summary per-kernel --launch-count "${NCU_LAUNCHES:-400}" \
    --section SpeedOfLight --section Occupancy \
    "$BIN/trajopt" -q bench configs/humanoid_walk.yaml --device cuda --frames 1000 --iterations 1 --no-sparse \
    > "$OUT/ncu_humanoid.txt" 2>&1
  echo "ncu exit code $?" >> "$OUT/ncu_humanoid.txt"
  grep -E "^  [A-Za-z_].*\(|Duration|Compute \(SM\) Throughput|Memory Throughput|Registers Per|Achieved Occupancy|ncu exit" \
    "$OUT/ncu_humanoid.txt" | head -120
else
  echo "ncu is not on the PATH: skipped"
fi
fi

if has suite; then
say "locomotion suite on the GPU"
suite_work=$(mktemp -d)
# shellcheck disable=SC2086  # SUITE_TASKS: task files and folders, split at spaces
PYTHONUNBUFFERED=1 timeout "${SUITE_TIMEOUT:-400}" python3 scripts/run_suite.py ${SUITE_TASKS:-} --trajopt "$BIN/trajopt" \
  --device cuda --jobs 4 --out "$suite_work/suite_gpu" 2>&1 | tee "$OUT/suite_gpu.txt"
echo "run_suite exit code ${PIPESTATUS[0]} (1: some task failed its checks; 124: stopped at SUITE_TIMEOUT)" | tee -a "$OUT/suite_gpu.txt"
mkdir -p "$OUT/suite_gpu"
cp "$suite_work/suite_gpu/summary.json" "$OUT/suite_gpu/summary.json" 2>/dev/null || echo "no summary.json: no run finished"
rm -rf "$suite_work"
fi

if has bcr-modes; then
say "device BCR modes: solve by explicit inverses, getrs or our kernel, pivoted or unpivoted LU"
# BCR_MODES: "SOLVE:LU ..." pairs (SOLVE inverse, lu, kernel or couplings; LU cublas, own, nopivot or own-nopivot).
for cfg in ${BCR_MODES:-inverse:cublas lu:cublas inverse:nopivot lu:nopivot kernel:nopivot kernel:cublas}; do
  solve=${cfg%%:*} lu=${cfg##*:}
  timeout 60 "$BIN/gpu_bcr_bench" --solve "$solve" --lu "$lu" --profile --reps 3 126:120 126:188 1001:188 2>&1 |
    tee "$OUT/bcr_${solve}_${lu}.txt"
  TRAJOPT_GPU_BCR_SOLVE=$solve TRAJOPT_GPU_BCR_LU=$lu timeout 90 "$BIN/trajopt" -q bench configs/humanoid_walk.yaml \
    --device cuda --frames 1000 --frames 4000 --iterations 2 --no-sparse --json "$OUT/bench_humanoid_${solve}_${lu}.json" 2>&1 |
    tee "$OUT/bench_humanoid_${solve}_${lu}.txt"
done
fi

say "done"
