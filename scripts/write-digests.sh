#!/usr/bin/env bash
# (Re)writes the SHA-256 of every shipped file into its folder's metadata: policy.json's
# "sha256" in data/demonstrators/<env>/<quality>/ and metadata.json's gairl.sha256 in
# data/demos/<env>/<quality>/. Loading checks them (docs/demonstrations.md); run this after
# changing a shipped file on purpose (scripts/make-demonstrators.sh writes them itself). Usage:
#   scripts/write-digests.sh [BUILD_DIR]        (from the repository root; default build/Release)
set -euo pipefail
build=${1:-build/Release}
shopt -s nullglob
folders=(data/demonstrators/*/* data/demos/*/*)
[ ${#folders[@]} -gt 0 ] || { echo "write-digests: no shipped folders under data/" >&2; exit 1; }
"$build/apps/gairl" demos digest "${folders[@]}"
