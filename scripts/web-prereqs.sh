# Sourced by scripts/test-web.sh and scripts/bench-live.sh: checks what the browser scripts need
# (the built gairl, node, Debian's chromium) and installs playwright-core from
# web/package-lock.json once (no browser is downloaded). Needs $build and $1 = the caller's name;
# sets $gairl and $chromium.
web_prereqs() {
  local who=$1
  gairl="$build/apps/gairl"
  chromium=${CHROMIUM:-/usr/bin/chromium}
  [ -x "$gairl" ] || { echo "$who: $gairl is not built" >&2; exit 1; }
  command -v node >/dev/null || { echo "$who: node is missing (scripts/install-deps.sh)" >&2; exit 1; }
  [ -x "$chromium" ] || { echo "$who: $chromium is missing (scripts/install-deps.sh)" >&2; exit 1; }
  if [ ! -f web/node_modules/playwright-core/package.json ]; then
    echo "$who: npm ci (playwright-core from web/package-lock.json)"
    (cd web && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --silent)
  fi
}
