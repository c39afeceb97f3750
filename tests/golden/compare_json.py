#!/usr/bin/env python3
"""The JSON outputs of tests/golden/cases.txt against the ones kept in tests/golden/outputs/.

A refactoring must leave every output as it was: this runs each case and compares its JSON with
the kept one, key by key. Left out of the comparison: wall times (`timings` objects and every key
ending in `seconds`), which no two runs share. Numbers compare equal within a relative 1e-12 (the
last bits of a double may differ between compilers' floating-point contraction; any change of a
computation shows far above that); everything else exactly. `reproduce`'s `checks` are compared
as a set of lines: since the verdict moved into the library they come in certify's stage order.

Usage: compare_json.py TUBECERT SOURCE_DIR            compare (the CTest test golden_json)
       compare_json.py TUBECERT SOURCE_DIR --write    keep the current outputs (after a change
                                                      that is meant to alter them: say why in
                                                      the commit)"""
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def cases():
    for line in open(os.path.join(HERE, "cases.txt"), encoding="utf-8"):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        name, args = (p.strip() for p in line.split("|", 1))
        yield name, args.split()


def normalise(value, path=""):
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if k == "timings" or k.endswith("seconds"):
                continue
            out[k] = normalise(v, path + "/" + k)
        if path == "" and value.get("command") == "reproduce" and isinstance(out.get("checks"), list):
            out["checks"] = sorted(out["checks"], key=lambda c: json.dumps(c, sort_keys=True))
        return out
    if isinstance(value, list):
        return [normalise(v, path + "[]") for v in value]
    return value


def differences(a, b, path="", out=None, limit=20):
    out = [] if out is None else out
    if len(out) >= limit:
        return out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}/{k}: {'missing now' if k not in b else 'new'}")
            else:
                differences(a[k], b[k], f"{path}/{k}", out, limit)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items kept, {len(b)} now")
        for i, (x, y) in enumerate(zip(a, b)):
            differences(x, y, f"{path}[{i}]", out, limit)
    elif isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        if a != b:
            out.append(f"{path}: kept {json.dumps(a)[:120]}, now {json.dumps(b)[:120]}")
    elif not math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0):
        out.append(f"{path}: kept {a!r}, now {b!r}")
    return out


def run(tubecert, source, args):
    with tempfile.TemporaryDirectory() as tmp:
        argv = [tubecert, "--json"] + [a.replace("{tmp}", tmp) for a in args]
        p = subprocess.run(argv, cwd=source, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        sys.exit(f"golden: {' '.join(argv)} exited {p.returncode}: {p.stderr[-2000:]}")
    return p.returncode, json.loads(p.stdout)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    tubecert, source = sys.argv[1], sys.argv[2]
    write = "--write" in sys.argv[3:]
    failed = 0
    for name, args in cases():
        status, out = run(tubecert, source, args)
        kept_path = os.path.join(HERE, "outputs", name + ".json")
        if write:
            with open(kept_path, "w", encoding="utf-8") as f:
                json.dump({"exit_status": status, "output": normalise(out)}, f, indent=1, sort_keys=True)
                f.write("\n")
            print(f"golden: kept {name}")
            continue
        kept = json.load(open(kept_path, encoding="utf-8"))
        diffs = differences({"exit_status": kept["exit_status"], "output": kept["output"]},
                            {"exit_status": status, "output": normalise(out)})
        if diffs:
            failed += 1
            print(f"golden: {name}: {len(diffs)}{'+' if len(diffs) >= 20 else ''} differences:")
            for d in diffs:
                print("  " + d)
        else:
            print(f"golden: {name}: the same")
    if failed:
        sys.exit(f"golden: {failed} case(s) differ from tests/golden/outputs")


if __name__ == "__main__":
    main()
