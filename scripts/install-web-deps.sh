#!/usr/bin/env bash
# Installs the npm packages of the HTML report's front end (web/package-lock.json: three.js,
# esbuild, playwright-core) into web/node_modules. Set-up time only: the build and `binfuse report`
# never reach the network. Skipped when they are already installed at the locked versions.
set -euo pipefail
cd "$(dirname "$0")/../web"
if ! command -v npm > /dev/null; then
  echo "install-web-deps: npm not found (apt-get install nodejs npm): the report's 3D viewer will be missing" >&2
  exit 0
fi
if [[ -f node_modules/.package-lock.json && node_modules/.package-lock.json -nt package-lock.json ]] &&
   [[ -d node_modules/three && -d node_modules/esbuild && -d node_modules/playwright-core ]]; then
  echo "install-web-deps: web/node_modules up to date"
  exit 0
fi
echo "install-web-deps: npm ci in web/"
if ! npm ci --no-audit --no-fund --loglevel=error; then
  echo "install-web-deps: npm ci failed (is the npm registry reachable?): the report's 3D viewer will be missing" >&2
  exit 0
fi
