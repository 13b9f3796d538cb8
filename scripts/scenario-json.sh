#!/usr/bin/env bash
# Writes `pathtrack run FILE --json --no-record` of every shipped scenario (scenarios/*.toml)
# into OUTDIR, one NAME.json each, with its stderr in NAME.stderr and its exit code in NAME.code. Two such folders from two builds compare with
# `diff -r`: the bench's bit-identity checks (the released engine, a change that must not change
# what the bench computes) are this.
#
#   scripts/scenario-json.sh [BIN] OUTDIR      (BIN: default target/release/pathtrack)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -eq 2 ]; then
  bin=$1
  out=$2
elif [ $# -eq 1 ]; then
  bin="$repo/target/release/pathtrack"
  out=$1
else
  echo "usage: $0 [BIN] OUTDIR" >&2
  exit 2
fi
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$repo"
for f in scenarios/*.toml; do
  name=$(basename "$f" .toml)
  set +e
  "$bin" run "$f" --json --no-record >"$out/$name.json" 2>"$out/$name.stderr"
  echo $? >"$out/$name.code"
  set -e
done
echo "wrote $(ls "$out"/*.json | wc -l) scenarios' run --json to $out"
