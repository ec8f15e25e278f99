#!/usr/bin/env bash
# The browser end-to-end tests of `gairl serve` (tests/web/e2e.mjs) and `gairl study`
# (tests/web/study-e2e.mjs): Debian's chromium, headless, driven by playwright-core (pinned in
# web/package-lock.json; no browser is downloaded).
#   scripts/test-web.sh [BUILD_DIR] [--update-docs]
# Writes BUILD_DIR/web-test/ (logs, serve folder, screenshots/<env>.png) and
# BUILD_DIR/web-test-study/ (the study, its store, screenshots/study-*.png); --update-docs copies
# the screenshots to docs/screenshots/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/Release
update_docs=0
for a in "$@"; do
  case $a in
    --update-docs) update_docs=1 ;;
    *) build=$a ;;
  esac
done
. scripts/web-prereqs.sh
web_prereqs test-web
CHROMIUM="$chromium" node tests/web/e2e.mjs "$gairl" "$build/web-test"
CHROMIUM="$chromium" node tests/web/study-e2e.mjs "$gairl" "$build/web-test-study"
if [ $update_docs = 1 ]; then
  mkdir -p docs/screenshots
  cp "$build"/web-test/screenshots/*.png "$build"/web-test-study/screenshots/*.png docs/screenshots/
  echo "test-web: screenshots copied to docs/screenshots/"
fi
