#!/usr/bin/env bash
# The editor's preview latency in headless Chromium: slider change -> first (96 px) and
# refined (320 px) image, Cook-Torrance sphere, with 8 and with 24 slots. Prints the
# figures and the load average; writes them as JSON to the file given (default
# timings.json in the current folder).
#
#   crates/lustre-editor/e2e/timings.sh [OUT.json]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="$(realpath -m "${1:-timings.json}")"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
LUSTRE_TIMINGS="$out" LUSTRE_E2E_ONLY="preview timings" bash "$here/run.sh"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "written: $out"
