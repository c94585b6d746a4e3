#!/usr/bin/python3
"""A strip of frames of a result, side by side in one PNG (for docs/results.md and the README).

    scripts/render_strip.py RESULT_DIR OUT.png [--frames 5] [--size 240x135] [--camera side] [--trajopt BIN]

Renders `--frames` evenly spaced instants from t = 0 to the end of the motion with
`trajopt render` (off-screen, OSMesa) and joins them left to right with a 2-pixel white gap.
Runs with Debian's python3 (python3-pil). Exit code: trajopt's when rendering fails, else 0.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

from PIL import Image

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("result")
    ap.add_argument("out")
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--size", default="240x135")
    ap.add_argument("--camera", default="side", choices=["follow", "fixed", "side", "top"])
    ap.add_argument("--trajopt", default=os.path.join(REPO, "build", "apps", "trajopt"))
    a = ap.parse_args()
    result = a.result if a.result.endswith(".json") else os.path.join(a.result, "result.json")
    with open(result) as f:
        doc = json.load(f)
    duration = doc["dt"] * (doc["num_frames"] - 1)
    fps = (max(2, a.frames) - 1) / duration  # frames at 0, duration / (k - 1), ..., duration
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [a.trajopt, "-q", "render", result, "--out", tmp, "--fps", repr(fps), "--size", a.size, "--camera",
               a.camera, "--overlays", "none", "--samples", "4"]
        r = subprocess.run(cmd)
        if r.returncode != 0:
            return r.returncode
        frames = [Image.open(p).convert("RGB") for p in sorted(glob.glob(os.path.join(tmp, "frame_*.png")))][: a.frames]
        if not frames:
            print("render_strip: trajopt render wrote no frames", file=sys.stderr)
            return 1
        w, h = frames[0].size
        gap = 2
        strip = Image.new("RGB", (len(frames) * w + (len(frames) - 1) * gap, h), "white")
        for k, im in enumerate(frames):
            strip.paste(im, (k * (w + gap), 0))
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        strip.save(a.out, optimize=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
