#!/usr/bin/env bash
# Everything a contributor must keep green, in one command (README, "Test it").
# Rust: format, lints, unit and integration tests, the core without default features, docs.
# Python: the pytest end-to-end suite in gcs-scripts/, from a virtual environment made from
# gcs-scripts/requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace
# The flight core embeds without the link's async stack, and every crate's docs build clean.
cargo check -p autopilot --no-default-features
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace

# The end-to-end suite drives the release binary, as a user would.
cargo build --release -p x4-cli --bin x4
# Its SITL tests fly at real time: let the kernel write the builds' gigabytes out first, so
# its writeback does not compete with them for the two cores.
sync
venv=gcs-scripts/.venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r gcs-scripts/requirements.txt
X4_BIN="$PWD/target/release/x4" "$venv/bin/python" -m pytest -q gcs-scripts/tests
