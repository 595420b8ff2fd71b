#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (unit, property, integration and doc
# tests) and the browser tests of the replay page. Installs what the tests need when it is
# missing (Debian's chromium, playwright-core from npm, mavsdk and pymavlink from PyPI), so it
# works on a fresh machine.
set -euo pipefail
cd "$(dirname "$0")/.."

# MAVSDK-Python and pymavlink for the plan-import test (crates/swarmfield-cli/tests/consumers.rs),
# in a virtual environment under target/ unless $SWARMFIELD_PYTHON is given. Without them the
# test skips (and fails under CI=true).
if [ -z "${SWARMFIELD_PYTHON:-}" ] && command -v python3 >/dev/null; then
  venv=target/test-python
  if ! "$venv/bin/python" -c 'import mavsdk, pymavlink' 2>/dev/null; then
    python3 -m venv "$venv" && "$venv/bin/pip" install --quiet mavsdk pymavlink ||
      echo "scripts/test.sh: could not install mavsdk and pymavlink into $venv" >&2
  fi
  if [ -x "$venv/bin/python" ]; then
    export SWARMFIELD_PYTHON="$PWD/$venv/bin/python"
  fi
fi

cargo test --workspace --all-targets --locked
cargo test --workspace --doc --locked

if [ -f tests/browser/package.json ]; then
  if [ ! -x /usr/bin/chromium ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  fi
  if [ ! -d tests/browser/node_modules/playwright-core ]; then
    npm ci --prefix tests/browser --no-audit --no-fund
  fi
  page="$(mktemp -d)/paper.html"
  # paper.toml plans successfully, so any exit status but 0 (1 is a failed plan) means the page
  # the browser tests load is missing or not the one they expect: stop here (set -e).
  cargo run --release --locked -q -p swarmfield-cli -- run scenarios/paper.toml --html "$page" >/dev/null
  if [ ! -s "$page" ]; then
    echo "scripts/test.sh: $page was not written" >&2
    exit 1
  fi
  SWARMFIELD_REPLAY_HTML="$page" node --test tests/browser/
fi
