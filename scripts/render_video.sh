#!/usr/bin/env bash
# Renders a result straight to an MP4: `trajopt render` into a frames folder, then
# scripts/frames_to_mp4.sh.
#
#   scripts/render_video.sh RESULT.json [OUT.mp4] [trajopt render options...]
#
# OUT.mp4 defaults to video.mp4 beside RESULT.json; the frames go to frames/ beside it (or
# --out DIR). Every other option goes to `trajopt render` as it is (--fps F, --size WxH,
# --camera follow|fixed|side|top, --overlays LIST, --threads N, --package-path DIR, ...), and
# --fps also sets the video's frame rate. The trajopt executable is $TRAJOPT, else build/apps/trajopt
# in the repository, else `trajopt` on the PATH.
set -euo pipefail

die() { printf 'render_video.sh: error: %s\n' "$*" >&2; exit 2; }
usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

[[ $# -ge 1 ]] || usage
[[ "$1" == -h || "$1" == --help ]] && usage
RESULT=$1
shift
[[ -f "$RESULT" ]] || die "no such result file: $RESULT"
OUT=$(dirname -- "$RESULT")/video.mp4
if [[ $# -ge 1 && "$1" != -* ]]; then
  OUT=$1
  shift
fi

FPS=30
FRAMES=$(dirname -- "$RESULT")/frames
OUT_GIVEN=0
ARGS=("$@")
for ((i = 0; i < ${#ARGS[@]}; ++i)); do
  case "${ARGS[i]}" in
    --fps) FPS=${ARGS[i + 1]:-} ;;
    --fps=*) FPS=${ARGS[i]#--fps=} ;;
    --out) FRAMES=${ARGS[i + 1]:-}; OUT_GIVEN=1 ;;
    --out=*) FRAMES=${ARGS[i]#--out=}; OUT_GIVEN=1 ;;
  esac
done
[[ $OUT_GIVEN -eq 1 ]] || ARGS+=(--out "$FRAMES")

REPO_ROOT=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." && pwd -P)
if [[ -n "${TRAJOPT:-}" ]]; then
  EXE=$TRAJOPT
elif [[ -x "$REPO_ROOT/build/apps/trajopt" ]]; then
  EXE=$REPO_ROOT/build/apps/trajopt
else
  EXE=$(command -v trajopt) || die "trajopt not found: build it (scripts/setup.sh) or set TRAJOPT=/path/to/trajopt"
fi

"$EXE" render "$RESULT" "${ARGS[@]}"
"$REPO_ROOT/scripts/frames_to_mp4.sh" "$FRAMES" "$OUT" --fps "$FPS"
