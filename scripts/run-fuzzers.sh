#!/usr/bin/env bash
# Runs each libFuzzer target built in BUILD_DIR for SECONDS seconds (make fuzz), one after the other,
# and prints how long it ran and how many inputs it tried.
# Usage: scripts/run-fuzzers.sh BUILD_DIR SECONDS [TARGET...]   (default: every target, in turn)
# Naming one target per invocation lets two run side by side, one per core, for an hour-long run.
# Seeds: the project's scenes and bad-input corpus. The growing corpus stays in BUILD_DIR/corpus/,
# findings go to BUILD_DIR/findings/; the script fails if a target found anything.
set -euo pipefail
build_dir=$1
seconds=$2
shift 2
root=$(cd "$(dirname "$0")/.." && pwd)

declare -A seeds=(
  [SceneLoaderFuzzer]="$root/scenes/*.json $root/scenes/*/*.json $root/tests/data/bad/*.json"
  [ObjLoaderFuzzer]="$root/tests/data/bad/*.obj"
)
status=0
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(SceneLoaderFuzzer ObjLoaderFuzzer)
for target in "${targets[@]}"; do
  [ -n "${seeds[$target]+set}" ] || { echo "run-fuzzers.sh: unknown target '$target'" >&2; exit 2; }
  corpus="$build_dir/corpus/$target"
  findings="$build_dir/findings/$target"
  mkdir -p "$corpus" "$findings"
  # shellcheck disable=SC2086  # the globs are meant to expand
  cp -n ${seeds[$target]} "$corpus/" 2>/dev/null || true
  log="$build_dir/$target.log"
  # -rss_limit_mb: the targets cap meshes at 4 MiB, so more than 2 GiB is a finding.
  # -timeout: one input taking 10 s is a hang.
  if ! "$build_dir/$target" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
       -print_final_stats=1 -artifact_prefix="$findings/" >"$log" 2>&1; then
    status=1
    echo "$target: FOUND A PROBLEM; see $log and $findings/" >&2
    tail -n 40 "$log" >&2
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  time_s=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' || echo "?")
  corpus_size=$(find "$corpus" -type f | wc -l)
  echo "$target: ran ${time_s} s, tried ${runs} inputs, corpus ${corpus_size} files"
done
exit $status
