#!/usr/bin/env bash
# Turns a folder of numbered PNG frames (frame_00000.png, frame_00001.png, ... as `trajopt render`
# writes them) into an H.264 MP4 with ffmpeg.
#
#   scripts/frames_to_mp4.sh FRAME_DIR [OUT.mp4] [--fps F] [--crf Q]
#
# OUT.mp4 defaults to FRAME_DIR/../video.mp4 (beside the frames folder); --fps (default 30) must
# be the frame rate the frames were rendered at; --crf is x264's quality (default 20; lower is
# better and larger). The video is yuv420p so that every player shows it; odd frame sizes are
# padded by one pixel because yuv420p needs even ones. ffmpeg is installed by scripts/setup.sh.
set -euo pipefail

die() { printf 'frames_to_mp4.sh: error: %s\n' "$*" >&2; exit 2; }
usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

FPS=30
CRF=20
POSITIONAL=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --fps) [[ $# -ge 2 ]] || die "--fps needs a value"; FPS=$2; shift 2 ;;
    --crf) [[ $# -ge 2 ]] || die "--crf needs a value"; CRF=$2; shift 2 ;;
    -h | --help) usage ;;
    -*) die "unknown option '$1'" ;;
    *) POSITIONAL+=("$1"); shift ;;
  esac
done
[[ ${#POSITIONAL[@]} -ge 1 && ${#POSITIONAL[@]} -le 2 ]] || usage
FRAMES=${POSITIONAL[0]}
[[ -d "$FRAMES" ]] || die "no such frame folder: $FRAMES"
[[ -f "$FRAMES/frame_00000.png" ]] || die "$FRAMES has no frame_00000.png: render it with 'trajopt render RESULT.json --out $FRAMES'"
[[ "$FPS" =~ ^[0-9]+([.][0-9]+)?$ ]] && [[ "$FPS" != 0 ]] || die "--fps must be a positive number, got '$FPS'"
[[ "$CRF" =~ ^[0-9]+$ ]] && (( CRF <= 51 )) || die "--crf must be an integer 0..51, got '$CRF'"
OUT=${POSITIONAL[1]:-$(dirname -- "$FRAMES")/video.mp4}
command -v ffmpeg >/dev/null 2>&1 || die "ffmpeg not found: install it (apt-get install ffmpeg, or scripts/setup.sh)"

COUNT=$(find "$FRAMES" -maxdepth 1 -name 'frame_[0-9][0-9][0-9][0-9][0-9].png' | wc -l)
printf '==> %s frames from %s at %s fps -> %s\n' "$COUNT" "$FRAMES" "$FPS" "$OUT"
ffmpeg -hide_banner -loglevel error -y -framerate "$FPS" -i "$FRAMES/frame_%05d.png" \
  -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -preset medium -crf "$CRF" -pix_fmt yuv420p \
  -movflags +faststart "$OUT"
printf '==> wrote %s\n' "$OUT"
