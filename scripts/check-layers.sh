#!/usr/bin/env bash
# Checks the layer rules of docs/architecture.md on the sources: which tessera folders each folder
# may include, and which third-party headers it may use. Prints every include that breaks a rule
# (file:line: the include, and the rule) and exits 1 if there is any; exits 0 and says so otherwise.
# Usage: scripts/check-layers.sh [SOURCE_DIR]
set -euo pipefail
root=${1:-$(dirname "$0")/..}
cd "$root"

# The layers, lowest first; a folder may include its own layer and those listed for it.
declare -A may_include=(
  [core]="core"
  [geometry]="core geometry"
  [appearance]="core geometry appearance"
  [scene]="core geometry appearance scene"
  [render]="core geometry appearance scene render"
  [io]="core geometry appearance scene render io"
  [bench]="core geometry appearance scene render io bench"
  [app]="core geometry appearance scene render io bench app"
)
# Third-party headers a layer must not see (extended regular expressions on the included name):
# the core library (core to render) uses GLM and OpenMP only.
core_library_forbids='^(nlohmann/|tiny_obj_loader|stb_|xxhash|mpi|embree|CLI/|benchmark/)'
declare -A forbidden_headers=(
  [core]=$core_library_forbids [geometry]=$core_library_forbids [appearance]=$core_library_forbids
  [scene]=$core_library_forbids [render]=$core_library_forbids
  [io]='^(mpi|embree|CLI/|benchmark/)'
  [bench]='^(mpi|CLI/)'
)

broken=0
checked=0
for layer in "${!may_include[@]}"; do
  for dir in "include/tessera/$layer" "src/$layer"; do
    [[ -d $dir ]] || continue
    while IFS= read -r -d '' file; do
      checked=$((checked + 1))
      line_number=0
      while IFS= read -r line; do
        line_number=$((line_number + 1))
        [[ $line =~ ^[[:space:]]*#[[:space:]]*include[[:space:]]*[\<\"]([^\>\"]+)[\>\"] ]] || continue
        included=${BASH_REMATCH[1]}
        if [[ $included =~ ^tessera/([a-z]+)/ ]]; then
          target=${BASH_REMATCH[1]}
          if [[ " ${may_include[$layer]} " != *" $target "* ]]; then
            echo "$file:$line_number: includes $included: $layer may include only ${may_include[$layer]}"
            broken=$((broken + 1))
          fi
        elif [[ $included =~ ^tessera/ ]]; then
          echo "$file:$line_number: includes $included: every tessera header lives in a layer folder"
          broken=$((broken + 1))
        elif [[ -n ${forbidden_headers[$layer]:-} && $included =~ ${forbidden_headers[$layer]} ]]; then
          echo "$file:$line_number: includes <$included>: the $layer layer must not use that library"
          broken=$((broken + 1))
        fi
      done < "$file"
    done < <(find "$dir" -name '*.[ch]pp' -print0)
  done
done

if [[ $checked -eq 0 ]]; then
  echo "check-layers: no sources found under $root" >&2
  exit 1
fi
if [[ $broken -gt 0 ]]; then
  echo "check-layers: $broken includes break the layer rules (docs/architecture.md)"
  exit 1
fi
echo "check-layers: $checked files keep the layer rules"
