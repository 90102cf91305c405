#!/usr/bin/env bash
# Browser tests of the material editor: headless Chromium driven by playwright-core.
# Installs what is missing (Debian's chromium, the npm packages), builds the editor, runs
# `node --test`. Exit status is non-zero on any failure.
#
#   crates/lustre-editor/e2e/run.sh                 # the tests
#   LUSTRE_SCREENSHOTS=docs/images crates/lustre-editor/e2e/run.sh   # and screenshots
#   crates/lustre-editor/e2e/timings.sh timings.json                  # preview latency only
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"

if [ ! -x /usr/bin/chromium ]; then
  echo "e2e: installing chromium (Debian package)"
  sudo_cmd=""
  if [ "$(id -u)" != 0 ]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get update -qq
  $sudo_cmd env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi

cd "$here"
if [ ! -d node_modules/playwright-core ]; then
  echo "e2e: npm ci"
  npm ci --no-audit --no-fund --silent
fi

echo "e2e: building the editor"
(cd "$root" && cargo build -q -p lustre-editor --example serve)
export LUSTRE_EDITOR_BIN="${LUSTRE_EDITOR_BIN:-${CARGO_TARGET_DIR:-$root/target}/debug/examples/serve}"
case "${LUSTRE_SCREENSHOTS:-}" in
  ""|/*) ;;
  *) export LUSTRE_SCREENSHOTS="$root/$LUSTRE_SCREENSHOTS" ;;
esac

echo "e2e: running the browser tests"
# LUSTRE_E2E_ONLY: run only the tests whose names match (timings.sh uses it).
if [ -n "${LUSTRE_E2E_ONLY:-}" ]; then
  exec node --test --test-concurrency=1 --test-reporter=spec --test-name-pattern="$LUSTRE_E2E_ONLY" editor.test.mjs
fi
exec node --test --test-concurrency=1 --test-reporter=spec editor.test.mjs workflow.test.mjs inputs.test.mjs
