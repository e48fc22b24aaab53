#!/usr/bin/env bash
# Renders every scene in scenes/ small with the given tessera binary (for the sanitizer run) and
# fails on the first render that does not exit 0 or reports a NaN pixel.
# Usage: scripts/render-all-scenes.sh path/to/tessera
set -euo pipefail
tessera=${1:?usage: scripts/render-all-scenes.sh path/to/tessera}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
count=0
while IFS= read -r -d '' scene; do
  name=$(basename "$scene" .json)
  # A scene that reads the third-party scenes beside the repository (../shared/scenes) is skipped
  # where they are missing, as the tests that use them are.
  missing=""
  while IFS= read -r file; do
    [ -e "$(dirname "$scene")/$file" ] || missing=$file
  done < <(grep -o '"file": *"[^"]*shared/scenes/[^"]*"' "$scene" | sed 's/.*"\([^"]*\)"$/\1/')
  if [ -n "$missing" ]; then
    echo "render-all-scenes: $scene skipped: $missing is not there"
    continue
  fi
  "$tessera" render "$scene" --width 160 --height 120 --spp 4 --quiet \
    -o "$work/$name.png" --stats "$work/$name.json"
  if ! grep -q '"nan_pixels": 0' "$work/$name.json"; then
    echo "render-all-scenes: $scene has NaN pixels" >&2
    exit 1
  fi
  count=$((count + 1))
done < <(find scenes -name '*.json' -print0 | sort -z)
echo "render-all-scenes: $count scenes rendered without error or NaN"
