#!/usr/bin/env bash
# Runs one Node test of the live view: run.sh STEREONAV_BIN SCREENSHOT_DIR TEST_FILE [needs-browser|needs-modules].
# Skips (exit 77, "skipped" in CTest) when Node, the npm packages (scripts/install-deps.sh runs
# `npm ci` here) or, for the browser test, Debian's chromium are missing.
set -u
cd "$(dirname "$0")"
if ! command -v node >/dev/null; then echo "SKIP: node is not installed (scripts/install-deps.sh)"; exit 77; fi
if [ "${4:-}" = needs-modules ] && [ ! -d node_modules/@foxglove/ws-protocol ]; then
  echo "SKIP: run 'npm ci' in tests/web (scripts/install-deps.sh does)"; exit 77
fi
if [ "${4:-}" = needs-browser ]; then
  if [ ! -d node_modules/puppeteer-core ]; then echo "SKIP: run 'npm ci' in tests/web (scripts/install-deps.sh does)"; exit 77; fi
  if [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then echo "SKIP: Debian's chromium is not installed"; exit 77; fi
fi
STEREONAV_BIN=$1 STEREONAV_TEST_OUT=$2 exec node --test "$3"
