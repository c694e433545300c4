#!/usr/bin/env bash
# Rebuild the viewer's JavaScript bundle from viewer/src with the versions
# pinned in viewer/package-lock.json (three.js, esbuild). Needs node and the
# npm registry; installing hexcpg and viewing a walk need neither: the
# bundle is committed and inlined into every viewer.html.
set -euo pipefail
cd "$(dirname "$0")/../viewer"
npm ci --no-audit --no-fund
npx esbuild src/viewer.js --bundle --format=iife --minify --target=es2020 \
    --legal-comments=eof --outfile=../src/hexcpg/app/viewer/bundle.js
echo "wrote src/hexcpg/app/viewer/bundle.js ($(wc -c < ../src/hexcpg/app/viewer/bundle.js) bytes)"
