#!/usr/bin/env bash
# The report's browser end-to-end test: builds `jounce report` (release) for the default model and
# for a nonlinear one, opens each index.html in headless Chromium (Debian `chromium`, driven by
# playwright-core from npm) and checks it (report.mjs). Installs chromium with apt-get when it
# is missing and root or passwordless sudo is available; when the browser (or node/npm) cannot be
# had, says SKIPPED — never "passed" — and exits 0.
# The screenshot goes to target/browser-report/report.png; UPDATE_SCREENSHOT=1 writes
# docs/img/report.png (the README's) instead.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"

skip() { echo "browser test: SKIPPED ($1)"; exit 0; }

if [ ! -x /usr/bin/chromium ]; then
  if [ "$(id -u)" = 0 ]; then
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 || true
  elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    (sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 || true
  fi
fi
[ -x /usr/bin/chromium ] || skip "chromium is not installed and could not be installed (needs apt-get with root or sudo)"
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || skip "node and npm are needed to drive the browser"

cd "$here"
npm ci --no-audit --no-fund --silent || skip "npm ci could not install playwright-core (no registry access?)"

# JOUNCE_BIN: a jounce binary already built (.ci/run passes the release build's); else build one.
bin="${JOUNCE_BIN:-}"
if [ -z "$bin" ]; then
  cargo build --release -p jounce-cli --locked -q
  bin="$root/target/release/jounce"
fi
case "$bin" in /*) ;; *) bin="$root/$bin" ;; esac
out="$root/target/browser-report"
rm -rf "$out"
mkdir -p "$out"
shot="$out/report.png"
[ "${UPDATE_SCREENSHOT:-0}" = 1 ] && shot="$root/docs/img/report.png" && mkdir -p "$root/docs/img"
start=$(date +%s%N)
"$bin" report --out "$out/full-car-10dof"
end=$(date +%s%N)
echo "default report: $(( (end - start) / 1000000 )) ms wall clock (release build)"
"$bin" report full-car-7dof-nonlinear --speeds 40,80km/h --out "$out/full-car-7dof-nonlinear"
node report.mjs "$out/full-car-10dof" "$shot"
node report.mjs "$out/full-car-7dof-nonlinear"
