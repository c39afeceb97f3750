#!/usr/bin/env bash
# Mutation testing for tubecert (not run by CI; see docs/mutation-testing.md).
#
# Each mutation below is one deliberate bug: an exact code fragment in one file and its
# replacement. For each, the script applies it to a scratch copy of the source tree (never the
# working tree), rebuilds incrementally in one build directory, runs the whole ctest suite and
# reports CAUGHT (some test failed), SURVIVED (every test passed), BUILD-FAILED (the mutant
# does not compile) or STALE (the fragment is not found exactly once: the list needs updating).
#
#   scripts/mutation_test.sh [--rev REV] [--overlay FILE]... [--take REV:FILE]... [--drop FILE]...
#                            [--only ID[,ID...]] [--fast] [--tree DIR] [--build DIR] [--jobs N]
#                            [--timeout S] [--report FILE] [--fresh] [--list]
#
#   --rev REV       the commit to test (default HEAD), exported with `git archive` to --tree
#   --overlay FILE  also copy FILE (a path relative to the repository) from the working tree
#                   into the scratch tree, e.g. uncommitted work; repeatable
#   --take REV:FILE take FILE as it is at revision REV instead (e.g. an older test file, to
#                   see which mutations the tests of that time miss); repeatable
#   --drop FILE     delete FILE from the scratch tree (e.g. a newer test file); repeatable
#   --only IDS      run only these mutations (comma-separated ids; see --list)
#   --fast          stop the test run at the first failure (CAUGHT is then known sooner, but
#                   the report names only the first failing test)
#   --tree DIR      scratch source tree (default /tmp/tubecert-mut-tree)
#   --build DIR     build directory (default /tmp/tubecert-mut-build); reused between runs
#   --jobs N        build and test parallelism (default 2)
#   --timeout S     per-test timeout in seconds (default 900); a timeout counts as CAUGHT
#   --report FILE   also write the result table (markdown) to FILE
#   --fresh         re-export the tree even if it holds the same revision
#   --list          print the mutations and exit
#
# The baseline (no mutation) must build and pass every test, otherwise the script stops.
# The library is built shared in the scratch build (BUILD_SHARED_LIBS=ON), so a mutation
# recompiles one file and relinks one library instead of every test executable.
# Exit status: 0 if no mutation survived, 1 if some survived, 2 on usage or setup errors.
set -euo pipefail

# ---- the mutations ---------------------------------------------------------------------------
# Records separated by blank lines; fields `id`, `file`, `what`, `old`, `new`. In `old` and
# `new`, the two characters \n stand for a line break. `old` must occur exactly once in `file`.
read -r -d '' MUTATIONS <<'EOF' || true
id: m20-weak-stop
file: src/invariance/mrpi.cpp
what: (M20) stopping rule weakened to alpha*M(s) <= eps (issue 8 a)
old: return alpha * (epsilon + M) <= epsilon;
new: return alpha * M <= epsilon;

id: m20-strict-stop
file: src/invariance/mrpi.cpp
what: (M20) stopping rule made strict: alpha*(eps + M) < eps
old: return alpha * (epsilon + M) <= epsilon;
new: return alpha * (epsilon + M) < epsilon;

id: m20-M-one-sided
file: src/invariance/mrpi.cpp
what: M(s) ignores the sums of h_W(-(A_K^i)' e_j) (right only for symmetric W)
old: if (minus_(j) > m) m = minus_(j);
new: 

id: hull-face-check
file: src/geometry/hull_nd.cpp
what: the face-structure check of the n-D hull removed (issue 8 b)
old: if (!checker.complete(n, bits)) return std::nullopt;
new: 

id: hull-point-beyond
file: src/geometry/hull_nd.cpp
what: the n-D hull check no longer rejects a point beyond a facet
old: if (sd > 0) return std::nullopt;  // a point beyond a facet
new: 

id: hull-edge-ends
file: src/geometry/hull_nd.cpp
what: face check: an edge is accepted whatever its number of end points
old: if (d == 1) return facets.size() == 2;
new: if (d == 1) return true;

id: hull-no-recursion
file: src/geometry/hull_nd.cpp
what: face check: a facet's ridges are not checked recursively
old: if (sub.empty() || !complete(d - 1, sub)) return false;
new: if (sub.empty()) return false;

id: polygon-left-out-lines
file: src/geometry/polygon2d.cpp
what: 2-D certificate: half-planes left out of the polygon not checked (issue 8 c)
old: if (strictly_out(Lq[i], v)) return std::nullopt;
new: 

id: polygon-convexity
file: src/geometry/polygon2d.cpp
what: 2-D certificate: the left-turn (strict convexity) test removed
old:     s.t1 = dx[j] * dy[j2];\n    s.t2 = dy[j] * dx[j2];\n    if (s.t1 <= s.t2) return std::nullopt;
new: 

id: polygon-winding
file: src/geometry/polygon2d.cpp
what: 2-D certificate: the one-turn (winding number 1) test removed
old: if (wraps != 1) return std::nullopt;
new: 

id: polygon-support-sign
file: src/geometry/polygon2d.cpp
what: sign error in the 2-D support query with edge directions (t = a rotated by +90 deg, x sign flipped)
old: const mpz_class tx = -(ay.get_num() * (d / ay.get_den()));
new: const mpz_class tx = ay.get_num() * (d / ay.get_den());

id: polygon-minkowski-parallel
file: src/geometry/polygon2d.cpp
what: 2-D Minkowski sum: parallel edges no longer advance both polygons
old: if (cmp >= 0) ++j;
new: if (cmp > 0) ++j;

id: gilbert-tan-tight-fresh
file: src/invariance/max_invariant.cpp
what: Gilbert-Tan: a tight (redundant) row counted as new
old: if (O.support(a) > g(i)) fresh.push_back(i);
new: if (O.support(a) >= g(i)) fresh.push_back(i);

id: gilbert-tan-cap-off-by-one
file: src/invariance/max_invariant.cpp
what: Gilbert-Tan: one iteration fewer than max_iterations allowed
old: if (t == opt.max_iterations) break;
new: if (t + 1 == opt.max_iterations) break;

id: cert-subset-strict
file: src/invariance/certificates.cpp
what: certificate P subset of Q: margin 0 (touching) no longer holds
old: Certificate c{std::move(name), m.margin >= 0, m.margin, ""};
new: Certificate c{std::move(name), m.margin > 0, m.margin, ""};

id: cert-sum-support-sign
file: src/invariance/certificates.cpp
what: certificate sum of mapped sets subset of Q: support added instead of subtracted
old: slack -= dir.dot(v);
new: slack += dir.dot(v);

id: cert-sum-split-unchecked
file: src/invariance/certificates.cpp
what: certificate P subset of Q1+Q2: fast path accepts a vertex without checking the split
old: if (q1 + q2 == v) {
new: if (true) {

id: lp-dual-feasibility
file: src/geometry/lp.cpp
what: exact LP: the floating-point basis accepted without checking dual feasibility
old: if (sgn(y(k)) < 0) return false;
new: if (sgn(y(k)) < -1) return false;

id: lp-primal-feasibility
file: src/geometry/lp.cpp
what: exact LP: the floating-point basis accepted without checking the other rows
old: if (s > b(i)) return false;
new: 
EOF

# ---- helpers ---------------------------------------------------------------------------------
mutpy() {  # mutpy list | mutpy apply ID TREE | mutpy restore TREE
  MUTATIONS="$MUTATIONS" python3 - "$@" <<'PY'
import json, os, sys

def parse(text):
    recs, cur = [], {}
    for line in text.splitlines() + [""]:
        if line.startswith("#"):
            continue
        if not line.strip():
            if cur:
                recs.append(cur)
                cur = {}
            continue
        key, _, val = line.partition(": ")
        if key not in ("id", "file", "what", "old", "new"):
            # `new:` with nothing after it has no ": " separator.
            if line.rstrip(":") in ("old", "new"):
                key, val = line.rstrip(":"), ""
            else:
                sys.exit("mutation list: bad line: " + line)
        cur[key] = val.replace("\\n", "\n") if key in ("old", "new") else val
    for r in recs:
        for k in ("id", "file", "what", "old", "new"):
            if k not in r:
                sys.exit("mutation list: record without %s: %r" % (k, r))
    return recs

recs = parse(os.environ["MUTATIONS"])
cmd = sys.argv[1]
if cmd == "list":
    for r in recs:
        print("%s\t%s\t%s" % (r["id"], r["file"], r["what"]))
elif cmd == "apply":
    mid, tree = sys.argv[2], sys.argv[3]
    r = next((r for r in recs if r["id"] == mid), None)
    if r is None:
        sys.exit("unknown mutation " + mid)
    path = os.path.join(tree, r["file"])
    if not os.path.exists(path):
        print("file not found"); sys.exit(3)
    text = open(path, encoding="utf-8").read()
    n = text.count(r["old"])
    if n != 1:
        print("fragment found %d times" % n); sys.exit(3)
    with open(os.path.join(tree, ".mutation-backup.json"), "w", encoding="utf-8") as f:
        json.dump({"path": path, "text": text}, f)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace(r["old"], r["new"]))
elif cmd == "restore":
    tree = sys.argv[2]
    b = os.path.join(tree, ".mutation-backup.json")
    if os.path.exists(b):
        d = json.load(open(b, encoding="utf-8"))
        with open(d["path"], "w", encoding="utf-8") as f:  # a fresh mtime: the build sees it
            f.write(d["text"])
        os.remove(b)
PY
}

usage() { sed -n '2,33p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
REV=HEAD
TREE=/tmp/tubecert-mut-tree
BUILD=/tmp/tubecert-mut-build
JOBS=2
TIMEOUT=900
ONLY=""
REPORT=""
FAST=0
FRESH=0
OVERLAY=()
TAKE=()
DROP=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rev) REV=$2; shift 2 ;;
    --overlay) OVERLAY+=("$2"); shift 2 ;;
    --take) TAKE+=("$2"); shift 2 ;;
    --drop) DROP+=("$2"); shift 2 ;;
    --only) ONLY=$2; shift 2 ;;
    --fast) FAST=1; shift ;;
    --tree) TREE=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --timeout) TIMEOUT=$2; shift 2 ;;
    --report) REPORT=$2; shift 2 ;;
    --fresh) FRESH=1; shift ;;
    --list) mutpy list | while IFS=$'\t' read -r i f w; do printf '%-28s %-34s %s\n' "$i" "$f" "$w"; done; exit 0 ;;
    -h|--help) usage ;;
    *) echo "mutation_test.sh: unknown option $1" >&2; usage ;;
  esac
done
case "$TREE" in
  "$REPO"|"$REPO"/*) echo "mutation_test.sh: --tree must be outside the repository ($REPO)" >&2; exit 2 ;;
esac

SHA=$(git -C "$REPO" rev-parse --verify "$REV^{commit}") || { echo "mutation_test.sh: no such revision $REV" >&2; exit 2; }
# The stamp names what the scratch tree holds: the revision, then one line per changed file.
STAMP="$SHA"
for f in "${OVERLAY[@]}"; do
  [[ -f "$REPO/$f" ]] || { echo "mutation_test.sh: --overlay $f: no such file" >&2; exit 2; }
  STAMP+=$'\n'"overlay $f $(sha1sum "$REPO/$f" | cut -c1-12)"
done
for t in "${TAKE[@]}"; do
  r=${t%%:*} f=${t#*:}
  tsha=$(git -C "$REPO" rev-parse --verify "$r^{commit}" 2>/dev/null) && git -C "$REPO" cat-file -e "$tsha:$f" 2>/dev/null \
    || { echo "mutation_test.sh: --take $t: no such file at that revision" >&2; exit 2; }
  STAMP+=$'\n'"take $f $tsha"
done
for f in "${DROP[@]}"; do STAMP+=$'\n'"drop $f -"; done

# ---- the scratch tree ------------------------------------------------------------------------
mutpy restore "$TREE" 2>/dev/null || true  # an interrupted earlier run
apply_overlays() {
  local kind f x
  while read -r kind f x; do
    case "$kind" in
      overlay) mkdir -p "$TREE/$(dirname "$f")"; cp "$REPO/$f" "$TREE/$f"; echo "   overlay: $f (working tree)" ;;
      take) git -C "$REPO" archive "$x" -- "$f" | tar -x -m -C "$TREE"; echo "   take: $f at ${x:0:12}" ;;
      drop) rm -f "$TREE/$f"; echo "   drop: $f" ;;
    esac
  done < <(tail -n +2 <<< "$STAMP")
}
OLD_STAMP=""
[[ -f "$TREE/.mutation-stamp" ]] && OLD_STAMP=$(cat "$TREE/.mutation-stamp")
OLD_SHA=$(head -n 1 <<< "$OLD_STAMP")
if [[ $FRESH == 0 && "$OLD_STAMP" == "$STAMP" ]]; then
  :  # the tree is the one asked for
elif [[ $FRESH == 0 && -n "$OLD_SHA" ]] && git -C "$REPO" cat-file -e "$OLD_SHA^{commit}" 2>/dev/null; then
  # Update only what differs (files that did not change keep their times: incremental build).
  echo "== updating $TREE from ${OLD_SHA:0:12} to $REV ($SHA)"
  mapfile -t paths < <({ git -C "$REPO" diff --name-only --no-renames "$OLD_SHA" "$SHA"
                         tail -n +2 <<< "$OLD_STAMP" | cut -d' ' -f2; } | sort -u)
  present=()
  for f in "${paths[@]}"; do
    [[ -z "$f" ]] && continue
    if git -C "$REPO" cat-file -e "$SHA:$f" 2>/dev/null; then present+=("$f"); else rm -f "$TREE/$f"; fi
  done
  if [[ ${#present[@]} -gt 0 ]]; then git -C "$REPO" archive "$SHA" -- "${present[@]}" | tar -x -m -C "$TREE"; fi
  apply_overlays
  echo "$STAMP" > "$TREE/.mutation-stamp"
else
  echo "== exporting $REV ($SHA) to $TREE"
  rm -rf "$TREE"
  mkdir -p "$TREE"
  # -m: files get the current time, so a reused build directory rebuilds what changed.
  git -C "$REPO" archive "$SHA" | tar -x -m -C "$TREE"
  apply_overlays
  echo "$STAMP" > "$TREE/.mutation-stamp"
fi
trap 'mutpy restore "$TREE"' EXIT

LOGDIR="$BUILD/mutation-logs"
mkdir -p "$LOGDIR"
cmake -S "$TREE" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON > "$LOGDIR/configure.log" 2>&1 \
  || { echo "configure failed, see $LOGDIR/configure.log" >&2; exit 2; }

build() { cmake --build "$BUILD" -j "$JOBS" > "$1" 2>&1; }
run_tests() {  # run_tests LOG -> 0 if all passed
  local extra=()
  [[ $FAST == 1 ]] && extra+=(--stop-on-failure)
  rm -f "$BUILD/Testing/Temporary/LastTestsFailed.log"
  ctest --test-dir "$BUILD" -j "$JOBS" --timeout "$TIMEOUT" "${extra[@]}" > "$1" 2>&1
}
failed_tests() {
  if [[ -f "$BUILD/Testing/Temporary/LastTestsFailed.log" ]]; then
    cut -d: -f2 "$BUILD/Testing/Temporary/LastTestsFailed.log" | paste -sd, -
  fi
}

echo "== baseline build"
t0=$SECONDS
build "$LOGDIR/baseline-build.log" || { echo "baseline build failed, see $LOGDIR/baseline-build.log" >&2; exit 2; }
echo "== baseline tests"
if ! run_tests "$LOGDIR/baseline-test.log"; then
  echo "baseline tests fail ($(failed_tests)); see $LOGDIR/baseline-test.log" >&2
  exit 2
fi
echo "   baseline passes ($((SECONDS - t0)) s)"

# ---- the mutations ---------------------------------------------------------------------------
declare -a IDS FILES WHATS
while IFS=$'\t' read -r id file what; do
  if [[ -n "$ONLY" && ",$ONLY," != *",$id,"* ]]; then continue; fi
  IDS+=("$id"); FILES+=("$file"); WHATS+=("$what")
done < <(mutpy list)
[[ ${#IDS[@]} -gt 0 ]] || { echo "no mutation selected" >&2; exit 2; }

ROWS=()
survived=0 caught=0 other=0
for k in "${!IDS[@]}"; do
  id=${IDS[$k]}
  t0=$SECONDS
  printf '%-28s ' "$id"
  if ! msg=$(mutpy apply "$id" "$TREE"); then
    verdict=STALE; detail=$msg; other=$((other + 1))
  elif ! build "$LOGDIR/$id-build.log"; then
    verdict=BUILD-FAILED; detail="see $LOGDIR/$id-build.log"; other=$((other + 1))
  elif run_tests "$LOGDIR/$id-test.log"; then
    verdict=SURVIVED; detail=""; survived=$((survived + 1))
  else
    verdict=CAUGHT; detail=$(failed_tests); caught=$((caught + 1))
  fi
  mutpy restore "$TREE"
  printf '%-12s %4d s  %s\n' "$verdict" "$((SECONDS - t0))" "$detail"
  ROWS+=("| \`$id\` | ${FILES[$k]} | ${WHATS[$k]} | **$verdict** | ${detail//|/\\|} |")
done
# Leave the build matching the restored tree.
build "$LOGDIR/final-build.log" || true

echo
echo "== summary: ${#IDS[@]} mutations, $caught caught, $survived survived, $other stale or not compiling"
echo "   revision $SHA"
tail -n +2 <<< "$STAMP" | sed 's/^/   /'
if [[ -n "$REPORT" ]]; then
  {
    echo "| id | file | mutation | result | failing tests |"
    echo "|---|---|---|---|---|"
    printf '%s\n' "${ROWS[@]}"
    echo
    echo "${#IDS[@]} mutations: $caught caught, $survived survived, $other stale or not compiling (revision ${SHA:0:12}$(tail -n +2 <<< "$STAMP" | awk '{printf "; %s %s", $1, $2}'))."
  } > "$REPORT"
  echo "   report: $REPORT"
fi
[[ $survived == 0 ]]
