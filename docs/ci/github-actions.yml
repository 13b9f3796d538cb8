# The bench's gate in GitHub Actions (docs/ci.md): build once with the cargo home and target/
# cached, install the binary, run `pathtrack check` on every shipped scenario, publish the
# JUnit results and keep the report and the recordings as artifacts, also when a bound fails.
# Copy to .github/workflows/pathtrack.yml.
name: pathtrack

on:
  push:
  pull_request:

permissions:
  contents: read
  checks: write          # the test report's check run
  pull-requests: write   # its comment on a pull request

jobs:
  gate:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - name: Rust toolchain
        run: rustup toolchain install 1.95 --profile minimal && rustup default 1.95
      - name: Cache the cargo home and target/
        uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            ~/.cargo/git
            target
          key: pathtrack-${{ runner.os }}-${{ hashFiles('Cargo.lock') }}
          restore-keys: pathtrack-${{ runner.os }}-
      - name: Build and install (the cached target/ is reused)
        run: cargo install --locked --path .
      - name: Check the scenarios' bounds
        run: |
          mkdir -p out
          pathtrack check --junit out/junit.xml --report out/report
      - name: Publish the JUnit results
        if: always()
        uses: EnricoMi/publish-unit-test-result-action@v2
        with:
          files: out/junit.xml
          check_name: pathtrack check
      - name: Keep the report and the recordings
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: pathtrack-report
          path: out/report/
          retention-days: 14
