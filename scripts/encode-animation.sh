#!/usr/bin/env bash
# Encodes a folder of tessera frames (frame_0001.png, ...) into OUT.mp4 (H.264, for players) and
# OUT.gif (320 pixels wide, 12 frames per second, 128 colors: small enough for a README), when ffmpeg
# is installed; without it, says so and exits 0, the frames being the result.
# Usage: scripts/encode-animation.sh FRAMES_FOLDER FPS OUT
set -euo pipefail
frames=${1:?usage: scripts/encode-animation.sh FRAMES_FOLDER FPS OUT}
fps=${2:?usage: scripts/encode-animation.sh FRAMES_FOLDER FPS OUT}
out=${3:?usage: scripts/encode-animation.sh FRAMES_FOLDER FPS OUT}
if ! command -v ffmpeg >/dev/null 2>&1; then
  echo "encode-animation: ffmpeg is not installed, so no video; the frames are in $frames/" >&2
  echo "encode-animation: 'scripts/install-deps.sh video' installs it" >&2
  exit 0
fi
# tessera numbers frames with four digits, or more for animations of 10000 frames or more.
first=$(find "$frames" -maxdepth 1 -name 'frame_*.png' | sort | head -n 1)
[[ -n "$first" ]] || { echo "encode-animation: no frame_*.png in $frames" >&2; exit 1; }
digits=$(basename "$first" .png); digits=${digits#frame_}; digits=${#digits}
input="$frames/frame_%0${digits}d.png"
# Written under temporary names and renamed into place, like tessera's own files.
ffmpeg -y -loglevel error -framerate "$fps" -i "$input" -c:v libx264 -pix_fmt yuv420p -crf 18 \
  -movflags +faststart -f mp4 "$out.mp4.tmp"
mv "$out.mp4.tmp" "$out.mp4"
ffmpeg -y -loglevel error -framerate "$fps" -i "$input" \
  -vf "fps=12,scale=320:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=128:stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=3:diff_mode=rectangle" \
  -f gif "$out.gif.tmp"
mv "$out.gif.tmp" "$out.gif"
echo "encode-animation: wrote $out.mp4 and $out.gif"
