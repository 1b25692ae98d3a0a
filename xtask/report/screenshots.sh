#!/usr/bin/env bash
# Screenshots of a report as a person sees it, for checking by eye: the report page
# and the animation at two times, taken by headless Chromium (Debian's `chromium`).
#
#   bash xtask/report/screenshots.sh REPORT_DIR [OUT_DIR] [T1] [T2]
#
# REPORT_DIR holds index.html and animation.html (`occupant report RUN` writes
# RUN/report); OUT_DIR (default REPORT_DIR/screenshots) gets index.png (the top of the
# page), index_full.png (a tall window: the summary and the first plots),
# animation_T1.png and animation_T2.png (T in seconds, default 0.05 and 0.15: the page
# opens at animation.html#t=T and stays there, so the pictures are deterministic).
set -euo pipefail
report=$(cd "${1:?usage: screenshots.sh REPORT_DIR [OUT_DIR] [T1] [T2]}" && pwd)
out=${2:-$report/screenshots}
t1=${3:-0.05}
t2=${4:-0.15}
mkdir -p "$out"
out=$(cd "$out" && pwd)
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "no chromium: apt-get install chromium" >&2
    exit 1
fi
shot() { # FILE URL WIDTH HEIGHT
    "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
        --allow-file-access-from-files --virtual-time-budget=3000 \
        --window-size="$3,$4" --screenshot="$1" "$2" 2>/dev/null
    echo "$1"
}
shot "$out/index.png" "file://$report/index.html" 1400 1000
shot "$out/index_full.png" "file://$report/index.html" 1400 4200
shot "$out/animation_$t1.png" "file://$report/animation.html#t=$t1" 1060 720
shot "$out/animation_$t2.png" "file://$report/animation.html#t=$t2" 1060 720
