#!/usr/bin/env bash
# Regenerates the documentation's generated tables from the code: the scenario table of
# docs/guide/scenarios.md (each shipped scenario's own `description`, controllers and bounds),
# the controller keys of docs/guide/scenario-keys.md (each kind's parser) and the limits of
# docs/guide/commands.md (the loader's constants, `cli::limits()`). The same test that
# writes them here fails without this when they are stale
# (tests/suite/docs_consistency.rs). The README's printed output is checked by that test too;
# paste `cargo run --release -- run --no-record` into it by hand when it changes.
#
#   scripts/docs-tables.sh        (then review `git diff docs/`)
set -euo pipefail
cd "$(dirname "$0")/.."
PATHTRACK_BLESS_DOCS=1 cargo test --release --test suite docs_consistency -- --test-threads=1
git --no-pager diff --stat -- docs/
