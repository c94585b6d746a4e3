"""A stand-in for `trajopt` in the GPU assignment tests, which need GPUs this machine may not
have: `run ... --out DIR` writes a minimal schema-1 result.json that records the
CUDA_VISIBLE_DEVICES it saw and appends a line to $FAKE_TRAJOPT_LOG; it fails (exit 1, like a
CUDA error) when CUDA_VISIBLE_DEVICES equals $FAKE_TRAJOPT_FAIL_GPU. `validate` succeeds."""
import json
import os
import sys
import time


def main(argv):
    args = [a for a in argv if a not in ("-q", "-v")]
    if args[:1] == ["validate"]:
        return 0
    assert args[:1] == ["run"], argv
    out = args[args.index("--out") + 1]
    sets = [args[i + 1] for i, a in enumerate(args) if a == "--set"]
    gpu = os.environ.get("CUDA_VISIBLE_DEVICES")
    start = time.time()
    time.sleep(float(os.environ.get("FAKE_TRAJOPT_SLEEP", "0.2")))
    failed = gpu is not None and gpu == os.environ.get("FAKE_TRAJOPT_FAIL_GPU")
    if os.environ.get("FAKE_TRAJOPT_LOG"):
        with open(os.environ["FAKE_TRAJOPT_LOG"], "a", encoding="utf-8") as f:
            f.write(json.dumps({"gpu": gpu, "out": out, "start": start, "end": time.time(), "failed": failed}) + "\n")
    if failed:
        print("error: CUDA error: an illegal memory access was encountered (fake)", file=sys.stderr)
        return 1
    result = {"schema_version": 1, "fake": {"gpu": gpu, "sets": sets, "argv": argv},
              "solver": {"status": "converged", "iterations": 1, "objective": float(len(" ".join(sets))),
                         "constraint_inf": 0.0, "constraint_inf_relative": 0.0, "seconds": 0.0}}
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "result.json"), "w", encoding="utf-8") as f:
        json.dump(result, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
