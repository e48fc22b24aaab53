#!/usr/bin/env bash
# Proves that the core library (geometry, appearance, scene, render) knows none of the outer layers'
# libraries: no symbol it defines or uses comes from MPI, Embree, nlohmann/json, CLI11,
# tinyobjloader, stb or xxHash. Prints the offending symbols and exits 1 if there is any.
# Usage: scripts/check-core-symbols.sh path/to/libtessera_core.a
set -euo pipefail
library=${1:?usage: scripts/check-core-symbols.sh path/to/libtessera_core.a}
[[ -f $library ]] || { echo "check-core-symbols: no such library: $library" >&2; exit 1; }
symbols=$(nm -C "$library" 2>/dev/null | awk 'NF >= 2 { print $NF }')
[[ -n $symbols ]] || { echo "check-core-symbols: $library lists no symbols" >&2; exit 1; }
outer=$(grep -E 'MPI_|ompi_|embree|rtc[A-Z]|nlohmann|CLI::|tinyobj|stbi|XXH' <<<"$symbols" | sort -u || true)
if [[ -n $outer ]]; then
  echo "check-core-symbols: $library uses symbols of the outer layers' libraries:"
  head -n 20 <<<"$outer"
  exit 1
fi
echo "check-core-symbols: $(wc -l <<<"$symbols") symbols of $library, none from MPI, Embree, JSON, CLI11, OBJ or stb"
