#!/usr/bin/env bash
# Builds the web UI folder that `livgo serve --web BUILD/web` serves, with no CDN:
#   BUILD/web/{index.html,app.js,viewer.js,style.css}   copies of server/web/
#   BUILD/web/vendor/three/...                           the parts of three.js the viewer imports
# three.js (and playwright-core, for tests/server/web_ui.test.mjs) are installed from the npm
# registry with `npm ci` into BUILD/web-deps, pinned by server/web/package-lock.json; the install
# is skipped while BUILD/web-deps matches the lock (a hash in BUILD/web-deps/.lock.sha256).
# If npm fails, prints one warning, still installs the page (whose viewer then reports the
# missing 3D library) and exits 0. Idempotent, and silent when nothing changed.
# Usage: scripts/vendor_web.sh BUILD_DIR
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [[ $# -ne 1 ]]; then
  echo "usage: $0 BUILD_DIR" >&2
  exit 2
fi
mkdir -p "$1"
build=$(cd "$1" && pwd)
src=$root/server/web
deps=$build/web-deps
web=$build/web

# Copies $1 to $2 unless $2 already has the same bytes (keeps mtimes and output quiet).
install_file() {
  if ! cmp -s "$1" "$2"; then
    mkdir -p "$(dirname "$2")"
    cp "$1" "$2.tmp.$$"
    mv -f "$2.tmp.$$" "$2"
  fi
}

# --- npm dependencies into BUILD/web-deps
mkdir -p "$deps"
install_file "$src/package.json" "$deps/package.json"
install_file "$src/package-lock.json" "$deps/package-lock.json"
stamp=$deps/.lock.sha256
want=$(cat "$src/package.json" "$src/package-lock.json" | sha256sum | cut -d' ' -f1)
have=$(cat "$stamp" 2>/dev/null || true)
deps_ok=true
if [[ $want != "$have" || ! -d $deps/node_modules ]]; then
  rm -f "$stamp"
  npm_log=$deps/npm-ci.log
  if ! command -v npm >/dev/null 2>&1; then
    echo "vendor_web.sh: WARNING: npm not found; the web UI is installed without three.js (its 3D viewer will not work)" >&2
    deps_ok=false
  elif PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix "$deps" --no-audit --no-fund --loglevel=error \
      >"$npm_log" 2>&1; then
    echo "$want" >"$stamp"
    echo "vendor_web.sh: installed $(cd "$deps" && node -p 'Object.entries(require("./package.json").dependencies).map(([n, v]) => n + "@" + v).join(", ")' 2>/dev/null || echo "npm packages") into $deps"
  else
    echo "vendor_web.sh: WARNING: 'npm ci' failed (see $npm_log); the web UI is installed without three.js (its 3D viewer will not work)" >&2
    deps_ok=false
  fi
fi

# --- the page itself
for f in index.html app.js viewer.js style.css; do
  install_file "$src/$f" "$web/$f"
done

# --- three.js: the ES module build (three.module.js imports three.core.js in r170+) and the
# addons the viewer uses, at their package-relative paths, which the import map in index.html names.
if $deps_ok; then
  three=$deps/node_modules/three
  for f in build/three.module.js build/three.core.js examples/jsm/loaders/PLYLoader.js \
      examples/jsm/controls/OrbitControls.js LICENSE package.json; do
    if [[ -f $three/$f ]]; then
      install_file "$three/$f" "$web/vendor/three/$f"
    elif [[ $f != build/three.core.js ]]; then
      echo "vendor_web.sh: WARNING: $three/$f is missing; the 3D viewer will not work" >&2
    fi
  done
fi
