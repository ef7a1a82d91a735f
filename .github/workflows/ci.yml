# What a forge runs for every push and pull request: the same .ci/run as every stop, and on a
# pull request the numbers and figures it moves (aniso diff) in the job summary.
name: ci

on:
  push:
    branches: [main]
  pull_request:

jobs:
  ci:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
        with:
          # aniso diff reads the base branch's NUMBERS.csv and figures from git.
          fetch-depth: 0
      - uses: dtolnay/rust-toolchain@stable
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Tests (the README's test command on a clean clone)
        run: bash .ci/run
      - name: What this pull request moves
        if: github.event_name == 'pull_request'
        run: |
          git fetch --no-tags origin "${{ github.base_ref }}"
          {
            echo "## Numbers and figures this pull request moves"
            echo
            cargo run --release --quiet -- diff --md "origin/${{ github.base_ref }}"
          } >> "$GITHUB_STEP_SUMMARY"
