#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (unit, property, integration and doc
# tests), the Python package's tests and the browser tests of the replay page. Installs what
# they need when it is missing (a virtual environment with numpy, pytest, maturin, mavsdk and
# pymavlink from PyPI; Debian's chromium, playwright-core from npm), so it works on a fresh
# machine.
set -euo pipefail
cd "$(dirname "$0")/.."

# One virtual environment under target/ for the Python the tests use, with what they need from
# PyPI: numpy, pytest and maturin for the Python package (crates/swarmfield-py), mavsdk and
# pymavlink for the plan-import test (crates/swarmfield-cli/tests/consumers.rs, which skips
# without them, and fails under CI=true). A $SWARMFIELD_PYTHON given is used for the latter.
venv=target/pyenv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check numpy pytest "maturin>=1.9.4,<2" mavsdk pymavlink
export SWARMFIELD_PYTHON="${SWARMFIELD_PYTHON:-$PWD/$venv/bin/python}"

cargo test --workspace --all-targets --locked
cargo test --workspace --doc --locked

# The Python package (crates/swarmfield-py): built into a virtual environment under target/
# with what its tests need from PyPI (numpy, pytest, maturin), then its pytest suite, which
# also compares `plan` with the release binary's `run --json`.
cargo build --release --locked -q -p swarmfield-cli
"$venv/bin/python" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps ./crates/swarmfield-py
"$venv/bin/python" -m pytest -q crates/swarmfield-py/tests

if [ -f tests/browser/package.json ]; then
  if [ ! -x /usr/bin/chromium ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  fi
  if [ ! -d tests/browser/node_modules/playwright-core ]; then
    npm ci --prefix tests/browser --no-audit --no-fund
  fi
  page="$(mktemp -d)/paper.html"
  # paper.toml plans successfully, so any exit status but 0 (1 is a failed plan) means the page
  # the browser tests load is missing or not the one they expect: stop here (set -e). It is flown
  # guided, so the page has guide routes for the toggle's test.
  cargo run --release --locked -q -p swarmfield-cli -- run scenarios/paper.toml --method guided --html "$page" >/dev/null
  if [ ! -s "$page" ]; then
    echo "scripts/test.sh: $page was not written" >&2
    exit 1
  fi
  SWARMFIELD_REPLAY_HTML="$page" node --test tests/browser/
fi
