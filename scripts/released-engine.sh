#!/usr/bin/env bash
# The bench against the released rapier3d 0.36.1: in a temporary copy of this tree, the
# `[patch.crates-io]` table is removed from Cargo.toml and the bench is built with
# `--no-default-features` (the `engine-patches` feature off: the released code path wherever the
# plant would call the patched engine's own API). Then
#   1. the test suite runs against the released engine (skip with --no-tests), and
#   2. every shipped scenario's `run --json` (scripts/scenario-json.sh) is compared byte for byte
#      with the default build's (the patched engine).
# Exit 0 only if the tests pass and every scenario is identical. Run it before porting the
# patches to a new rapier release (vendor/rapier3d/PATCHES.md).
#
# The released build keeps its own target folder, `target/released-engine` (override with
# RELEASED_ENGINE_TARGET); its first build is seeded from `target/release`, so only the engine,
# the crates built on it and the bench compile.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
tests=1
for a in "$@"; do
  case "$a" in
    --no-tests) tests=0 ;;
    *) echo "usage: $0 [--no-tests]" >&2; exit 2 ;;
  esac
done
target=${RELEASED_ENGINE_TARGET:-$repo/target/released-engine}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The tree as it is (tracked and new files, not the ignored target folder).
(cd "$repo" && git ls-files -z --cached --others --exclude-standard) |
  (cd "$repo" && xargs -0 cp --parents -t "$work" 2>/dev/null || true)
python3 - "$work/Cargo.toml" <<'EOF'
import re, sys
p = sys.argv[1]
s = open(p).read()
t = re.sub(r'\n# [^\n]*\n\[patch\.crates-io\]\n(?:[^\[\n][^\n]*\n?)*', '\n', s)
t = re.sub(r'\n\[patch\.crates-io\]\n(?:[^\[\n][^\n]*\n?)*', '\n', t)
if re.search(r'^\[patch\.crates-io\]', t, re.M) or t == s:
    sys.exit("scripts/released-engine.sh: could not remove [patch.crates-io] from Cargo.toml")
open(p, 'w').write(t)
EOF
rm -rf "$work/vendor"
# Exactly the release the patches were made on (cargo re-resolves the engine from crates.io).
sed -i 's/^rapier3d = "0.36.1"$/rapier3d = "=0.36.1"/' "$work/Cargo.toml"
grep -q '^rapier3d = "=0.36.1"$' "$work/Cargo.toml" ||
  { echo "scripts/released-engine.sh: no 'rapier3d = \"0.36.1\"' line in Cargo.toml" >&2; exit 2; }

if [ ! -d "$target/release" ] && [ -d "$repo/target/release" ]; then
  echo "seeding $target from target/release"
  mkdir -p "$target"
  cp -a "$repo/target/release" "$target/"
fi

echo "== building the default (patched) engine's bench"
(cd "$repo" && cargo build --release --bin pathtrack)
# This binary, now: the tree may move on while the released engine builds.
cp "$repo/target/release/pathtrack" "$work/pathtrack-patched"
echo "== building against the released rapier3d (--no-default-features)"
(cd "$work" && CARGO_TARGET_DIR="$target" cargo build --release --no-default-features --bin pathtrack)
grep -A3 '^name = "rapier3d"$' "$work/Cargo.lock" | grep -E '^(version|source)' | sed 's/^/   released engine: /'

status=0
if [ $tests -eq 1 ]; then
  echo "== the test suite against the released engine"
  if ! (cd "$work" && CARGO_TARGET_DIR="$target" cargo test --release --no-default-features); then
    echo "the tests FAIL against the released engine"
    status=1
  fi
fi

echo "== every shipped scenario's run --json, patched against released"
(cd "$work" && scripts/scenario-json.sh "$work/pathtrack-patched" "$work/out-patched") >/dev/null
(cd "$work" && scripts/scenario-json.sh "$target/release/pathtrack" "$work/out-released") >/dev/null
same=0
differ=0
for f in "$work"/out-patched/*.json; do
  n=$(basename "$f" .json)
  if cmp -s "$f" "$work/out-released/$n.json" &&
     cmp -s "$work/out-patched/$n.code" "$work/out-released/$n.code"; then
    echo "   identical  $n ($(wc -c <"$f") bytes, exit $(cat "$work/out-patched/$n.code"))"
    same=$((same + 1))
  else
    echo "   DIFFERENT  $n"
    differ=$((differ + 1))
  fi
done
echo "$same scenarios byte-identical, $differ different"
[ $differ -eq 0 ] || status=1
exit $status
