#!/usr/bin/env bash
# Checks a report.html of `tubecert reproduce`: first without a browser
# (scripts/check_report_html.py: well-formed, unique ids, every figure captioned once, the
# sections in order), then in headless Chromium, reading the DOM of the rendered page:
#   - the page loads without an error (a script error, a failed resource, console.error);
#   - every figure renders with a non-zero size;
#   - no table is wider than the viewport (the check table measured opened), and the page does
#     not scroll sideways;
#   - every in-page link (the contents, the verdict's links) resolves to an element;
#   - the verdict box lies entirely within the first screen and says PASS, FINDING or FAIL;
#   - the check table is collapsed, and its status filter hides the rows of the other statuses;
#   - the browser supports ::details-content, through which the print stylesheet expands it;
# at two window sizes (1280×900 and 1024×768). It also writes a screenshot of the first
# screen next to the page (REPORT-first-screen.png), to look at.
#
#   scripts/check_report.sh [--html-only] REPORT.html...
#
# Exit 0 all hold, 1 a check failed, 2 usage, 77 Chromium is not installed (the browser part
# is skipped, with a message; the HTML part has run and passed): CTest reports that as
# skipped (tests/report/run_report_pages.sh). Chromium runs with a fresh profile and no
# network services (on a closed network it otherwise waits for them).
set -u
here=$(cd "$(dirname "$0")" && pwd)
html_only=0
if [ "${1:-}" = "--html-only" ]; then html_only=1; shift; fi
[ $# -ge 1 ] || { echo "usage: $0 [--html-only] REPORT.html..." >&2; exit 2; }

status=0
for report in "$@"; do
  [ -f "$report" ] || { echo "check_report: no such file: $report" >&2; exit 2; }
  python3 "$here/check_report_html.py" "$report" || status=1
done
[ $html_only = 1 ] && exit $status

chromium=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chromium" ]; then
  echo "check_report: SKIPPED the browser check: chromium is not installed (Debian: apt-get install chromium)"
  [ $status = 0 ] && exit 77 || exit $status
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/tubecert-check-report.XXXXXX")
trap 'rm -rf "$work"' EXIT

# The probe, put first into a copy of the page: it records errors from the start, and after
# the load writes what it measured into <pre id="tubecert-browser-check"> for --dump-dom.
cat > "$work/probe.html" <<'EOF'
<script>
(function () {
  var errors = [];
  window.addEventListener('error', function (e) {
    var t = e.target;
    errors.push(t && t !== window ? 'failed to load ' + (t.src || t.href || t.tagName) : 'error: ' + e.message);
  }, true);
  var ce = console.error;
  console.error = function () { errors.push('console.error: ' + Array.prototype.join.call(arguments, ' ')); ce.apply(console, arguments); };
  window.addEventListener('load', function () { setTimeout(function () {
    var r = {errors: errors, problems: [], viewport: [window.innerWidth, window.innerHeight]};
    var W = document.documentElement.clientWidth;
    var figs = document.querySelectorAll('figure');
    r.figures = figs.length;
    figs.forEach(function (f) {
      var s = f.querySelector('svg'), b = s ? s.getBoundingClientRect() : null;
      if (!b || !(b.width > 0 && b.height > 0)) r.problems.push('figure ' + f.id + ' renders with size ' + (b ? b.width + 'x' + b.height : 'none'));
      if (b && b.right > W + 1) r.problems.push('figure ' + f.id + ' is wider than the viewport (' + Math.round(b.right) + ' > ' + W + ')');
    });
    var details = document.querySelector('details.checks');
    if (!details) r.problems.push('no collapsible check table');
    else if (details.open) r.problems.push('the check table is open by default');
    function tables(where) {
      document.querySelectorAll('table').forEach(function (t, i) {
        var b = t.getBoundingClientRect();
        if (b.width > 0 && (b.right > W + 1 || b.left < -1)) {
          var h = t.closest('section, details, div.cols') || t;
          var sec = t.parentNode; while (sec && sec.previousElementSibling === null) sec = sec.parentNode;
          var head = ''; for (var e = t.parentNode; e && !head; e = e.previousElementSibling || e.parentNode) if (/^H[1-3]$/.test(e.tagName)) head = e.textContent;
          r.problems.push(where + 'table ' + i + ' under "' + head + '" spans ' + Math.round(b.left) + '..' + Math.round(b.right) + ', wider than the viewport (' + W + ')');
        }
      });
      if (document.documentElement.scrollWidth > W + 1) r.problems.push(where + 'the page scrolls sideways (' + document.documentElement.scrollWidth + ' > ' + W + ')');
    }
    tables('');
    if (details) {
      details.open = true;
      tables('with the check table open: ');
      var rows = details.querySelectorAll('tbody tr');
      var shown = function () { var n = 0; rows.forEach(function (x) { if (x.getBoundingClientRect().height > 0) ++n; }); return n; };
      r.check_rows = rows.length;
      if (shown() !== rows.length) r.problems.push('the filter "all" shows ' + shown() + ' of ' + rows.length + ' checks');
      ['fail', 'finding', 'pass'].forEach(function (s) {
        var input = document.getElementById('filter-' + s);
        if (!input) { r.problems.push('no filter ' + s); return; }
        input.click();
        var want = details.querySelectorAll('tbody tr.row-' + s).length;
        if (shown() !== want) r.problems.push('the filter ' + s + ' shows ' + shown() + ' rows, not the ' + want + ' ' + s + ' rows');
      });
      document.getElementById('filter-all') && document.getElementById('filter-all').click();
      details.open = false;
    }
    r.links = 0;
    document.querySelectorAll('a[href^="#"]').forEach(function (a) {
      ++r.links;
      var id = decodeURIComponent(a.getAttribute('href').slice(1));
      if (!document.getElementById(id)) r.problems.push('link ' + a.getAttribute('href') + ' resolves to nothing');
    });
    var v = document.getElementById('verdict');
    if (!v) r.problems.push('no verdict box');
    else {
      var b = v.getBoundingClientRect();
      r.verdict_box = [Math.round(b.top), Math.round(b.bottom)];
      if (b.top < 0 || b.bottom > window.innerHeight) r.problems.push('the verdict box (' + Math.round(b.top) + '..' + Math.round(b.bottom) + ') is not within the first screen (' + window.innerHeight + ')');
      var w = v.querySelector('.word');
      r.verdict = w ? w.textContent.trim() : '';
      if (['PASS', 'FINDING', 'FAIL'].indexOf(r.verdict) < 0) r.problems.push('the verdict says "' + r.verdict + '"');
    }
    // The print stylesheet expands the collapsed check table through ::details-content.
    if (!(window.CSS && CSS.supports('selector(::details-content)')))
      r.problems.push('this browser does not support ::details-content: a printout would leave the check table collapsed');
    var pre = document.createElement('pre');
    pre.id = 'tubecert-browser-check';
    pre.textContent = JSON.stringify(r);
    document.body.appendChild(pre);
  }, 0); });
})();
</script>
EOF

run_chromium() {  # URL WINDOW [extra options...]: the dumped DOM on stdout
  local url=$1 window=$2; shift 2
  local profile; profile=$(mktemp -d "$work/profile.XXXXXX")
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --disable-extensions \
    --user-data-dir="$profile" --hide-scrollbars --window-size="$window" --virtual-time-budget=10000 "$@" "$url" \
    2>>"$work/chromium.log"
}

for report in "$@"; do
  abs="$(cd "$(dirname "$report")" && pwd)/$(basename "$report")"
  copy="$(dirname "$abs")/.check-$(basename "$abs")"
  # The probe right after <head>, so that it is the page's first script.
  python3 - "$abs" "$work/probe.html" "$copy" <<'EOF'
import sys
page, probe, out = open(sys.argv[1], encoding="utf-8").read(), open(sys.argv[2]).read(), sys.argv[3]
i = page.index("<head>") + len("<head>")
open(out, "w", encoding="utf-8").write(page[:i] + "\n" + probe + page[i:])
EOF
  for window in 1280,900 1024,768; do
    : > "$work/chromium.log"
    run_chromium "file://$copy" "$window" --dump-dom > "$work/dom.html"
    python3 - "$work/dom.html" "$work/chromium.log" "$report" "$window" <<'EOF' || status=1
import html, json, re, sys
dom, log, report, window = open(sys.argv[1], encoding="utf-8", errors="replace").read(), open(sys.argv[2], errors="replace").read(), sys.argv[3], sys.argv[4]
m = re.search(r'<pre id="tubecert-browser-check">(.*?)</pre>', dom, re.S)
if not m:
    print(f"check_report: {report} at {window}: the page did not finish loading in Chromium (no probe result; {len(dom)} bytes of DOM)")
    sys.exit(1)
r = json.loads(html.unescape(m.group(1)))
problems = r["problems"] + r["errors"]
# Console messages of the page itself, as Chromium logs them.
problems += [l.strip() for l in log.splitlines() if ":CONSOLE(" in l or "Uncaught" in l]
for p in problems:
    print(f"check_report: {report} at {window}: {p}")
if problems:
    sys.exit(1)
print(f"check_report: {report} at {window}: no errors, {r['figures']} figures rendered, {r['links']} links resolve, "
      f"{r.get('check_rows', 0)} checks filtered, no table wider than {r['viewport'][0]} px, verdict {r['verdict']} "
      f"at {r['verdict_box'][0]}..{r['verdict_box'][1]} px of {r['viewport'][1]}")
EOF
  done
  rm -f "$copy"
  shot="${abs%.html}-first-screen.png"
  run_chromium "file://$abs" 1280,900 --screenshot="$shot" >/dev/null
  [ -s "$shot" ] && echo "check_report: first screen of $report: $shot" || { echo "check_report: no screenshot of $report"; status=1; }
done
exit $status
