#!/usr/bin/env python3
"""The layer order of docs/architecture.md ("Modules, in dependency order"), checked on the
#include lines of src/, include/ and proofs_check/.

The order is read from that section's table: a module may include only modules of its own row
or of a row above it. Rows numbered "—" come after the numbered ones, in the order listed.
An include against the order fails the test unless it is a known exception listed below
(each with the reason it is there); a known exception that no longer occurs fails too, so
that the list stays true.

Usage: check_layers.py SOURCE_DIR [--plant]   (--plant adds one upward include and succeeds
only if the check reports that one and nothing else: the CTest test layering_catches_a_planted_include)."""
import os
import re
import sys

# Known arrows against the order: (including file, included header) -> why it is still there.
KNOWN_EXCEPTIONS = {
    ("src/problem.cpp", "include/tubecert/io/user_number.h"):
        "validation words its messages with io::printable and the problem file's number rule; "
        "both belong below io (layer 12) and have not been moved yet",
}


def read_layers(root):
    """module key -> rank, from the table of docs/architecture.md."""
    text = open(os.path.join(root, "docs", "architecture.md"), encoding="utf-8").read()
    m = re.search(r"^## Modules, in dependency order\n(.*?)(?=^## )", text, re.S | re.M)
    if not m:
        sys.exit("check_layers: docs/architecture.md has no section 'Modules, in dependency order'")
    ranks, rank = {}, -1
    for line in m.group(1).splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 4 or not line.startswith("|") or cells[0] in ("#", "---"):
            continue
        if set(cells[0]) <= set("-"):
            continue
        rank = int(cells[0]) if cells[0].isdigit() else rank + 1
        names = re.findall(r"`([^`]+)`", cells[1])
        if not names:
            sys.exit("check_layers: a row of the table names no module: " + line)
        for name in names:
            key = name
            if name == "eval":
                key = "eval/disturbance" if "disturbance" in cells[1] else "eval/sweep"
            ranks[key] = rank
    return ranks


def module_of(path):
    """The module key of a repository path, or None for a path outside the layers."""
    p = path.split("/")
    if p[0] == "proofs_check":
        return "proofs_check/"
    if p[:2] == ["src", "cli"]:
        return "src/cli/"
    if path in ("include/tubecert/problem.h", "src/problem.cpp"):
        return "problem.h"
    if path in ("include/tubecert/error.h",):
        return "error.h"
    if path in ("include/tubecert/limits.h", "src/limits.cpp"):
        return "limits.h"
    if path == "src/parallel_for.h":
        return "parallel_for.h"
    if p[:2] == ["include", "tubecert"] and len(p) > 3:
        m = p[2]
    elif p[0] == "src" and len(p) > 2:
        m = p[1]
    else:
        return None
    if m == "eval":
        return "eval/disturbance" if p[-1].startswith("disturbance") else "eval/sweep"
    return m


def resolve(root, source, target):
    """The repository path an #include "target" in `source` names, or None (outside)."""
    if target.startswith("tubecert/proofs_check/"):
        return "proofs_check/" + target[len("tubecert/proofs_check/"):]
    if target.startswith("tubecert/"):
        return "include/" + target
    candidates = [os.path.join(os.path.dirname(source), target), "src/" + target, target]
    for c in candidates:
        c = os.path.normpath(c)
        if os.path.isfile(os.path.join(root, c)):
            return c
    return None


def arrows(root):
    include = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
    for top in ("src", "include", "proofs_check"):
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if not f.endswith((".h", ".hpp", ".cpp", ".cc")):
                    continue
                full = os.path.join(d, f)
                source = os.path.relpath(full, root)
                with open(full, encoding="utf-8", errors="replace") as fh:
                    for n, line in enumerate(fh, 1):
                        m = include.match(line)
                        if m:
                            yield source, n, m.group(1)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    ranks = read_layers(root)
    found = list(arrows(root))
    plant = "--plant" in sys.argv
    if plant:  # an upward arrow: the exact layer reaching the io layer
        found.append(("src/exact/linear_algebra.cpp", 0, "tubecert/io/problem_file.h"))
    bad, seen, unknown = [], set(), set()
    for source, n, target in found:
        path = resolve(root, source, target)
        if path is None:
            continue  # a system or third-party header
        a, b = module_of(source), module_of(path)
        if a is None or b is None:
            continue
        for key in (a, b):
            if key not in ranks:
                unknown.add(key)
        if a in ranks and b in ranks and ranks[b] > ranks[a]:
            if (source, path) in KNOWN_EXCEPTIONS:
                seen.add((source, path))
            else:
                bad.append(f"{source}:{n}: includes {target} ({b}, layer {ranks[b]}) from {a} (layer {ranks[a]})")
    stale = sorted(set(KNOWN_EXCEPTIONS) - seen)
    if plant:  # the planted arrow, and only it, must be reported
        caught = [b for b in bad if b.startswith("src/exact/linear_algebra.cpp:0: ")]
        print("check_layers --plant: the planted upward include was " + ("reported" if caught else "NOT reported"))
        return 0 if caught and len(bad) == 1 and not unknown and not stale else 1
    for key in sorted(unknown):
        print(f"check_layers: module '{key}' is not in the table of docs/architecture.md")
    for line in bad:
        print("check_layers: against the layer order: " + line)
    for source, path in stale:
        print(f"check_layers: known exception {source} -> {path} no longer occurs: remove it from KNOWN_EXCEPTIONS")
    if unknown or bad or stale:
        return 1
    print(f"check_layers: {len(found)} includes follow the layer order of docs/architecture.md "
          f"({len(KNOWN_EXCEPTIONS)} known exception(s))")
    return 0


if __name__ == "__main__":
    sys.exit(main())
