#!/usr/bin/env bash
# The labelled browser tests (issues 5 and 17): installs Debian's `chromium` when it is missing,
# builds, and runs the tests labelled `browser`: the demo's real report rendered headless (the
# screenshot must not be blank and every plot must have data), and the live monitor's page driven
# over DevTools while a replay records (tests/app/browser/monitor_page_browser.py). Minutes; not
# in the default suite.
set -euo pipefail
cd "$(dirname "$0")/.."
RIGTWIN_EXTRA_PKGS="chromium ${RIGTWIN_EXTRA_PKGS:-}" scripts/install-deps.sh
cmake --preset ci >/dev/null
cmake --build --preset ci --target rigtwin test_app_browser
ctest --test-dir build -L browser --output-on-failure "$@"
