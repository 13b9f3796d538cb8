# The bench's gate in GitLab CI (docs/ci.md): build once with the cargo home and target/
# cached (GitLab caches only paths inside the project, so CARGO_HOME moves there), install
# the binary, run `pathtrack check` on every shipped scenario, publish the JUnit results (the
# merge request's test report) and keep the report and the recordings as artifacts, also
# when a bound fails. Copy to .gitlab-ci.yml.
variables:
  CARGO_HOME: $CI_PROJECT_DIR/.cargo

pathtrack-check:
  image: rust:1.95
  timeout: 60 minutes
  cache:
    key:
      files:
        - Cargo.lock
    paths:
      - .cargo/registry
      - .cargo/git
      - target/
  script:
    - cargo install --locked --path .
    - export PATH="$CARGO_HOME/bin:$PATH"
    - mkdir -p out
    - pathtrack check --junit out/junit.xml --report out/report
  artifacts:
    when: always
    expire_in: 2 weeks
    paths:
      - out/report/
    reports:
      junit: out/junit.xml
