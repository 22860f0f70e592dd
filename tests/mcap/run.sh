#!/usr/bin/env bash
# Records a short simulated mission with `stereonav run --record` and reads the log with @mcap/core
# under Node: run.sh STEREONAV_BIN WORK_DIR. Skips (exit 77) when Node or the npm packages
# (scripts/install-deps.sh runs `npm ci` here) are missing.
set -eu
cd "$(dirname "$0")"
if ! command -v node >/dev/null; then echo "SKIP: node is not installed (scripts/install-deps.sh)"; exit 77; fi
if [ ! -d node_modules/@mcap/core ]; then echo "SKIP: run 'npm ci' in tests/mcap (scripts/install-deps.sh does)"; exit 77; fi
mkdir -p "$2"
"$1" run --world room --time-limit 12 --record "$2/run.mcap" --out "$2/run" >/dev/null
STEREONAV_LOG="$2/run.mcap" exec node --test read_log.test.mjs
