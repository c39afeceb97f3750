#!/usr/bin/env python3
"""Checks that docs/tutorial.md quotes the program's output as it is.

    check_quotes.py TUTORIAL.md OUTPUTS_DIR

OUTPUTS_DIR holds, for the i-th command run by run_tutorial.sh, the files i.cmd (the command
line) and i.out (its stdout and stderr). Two rules:

1. A fenced block that follows a `$ tubecert ...` line (before the next one) is an excerpt
   of that command's output: each of its non-empty lines, with runs of blanks collapsed,
   must occur in one line of the output (collapsed the same way). "…" or "..." marks an
   elision: the pieces between them must occur in that order in one output line.
2. A number the prose quotes with three or more significant digits (e.g. 1681, 0.33765723,
   15.41) must occur in the output of some command of the page, as the same digits (a
   prose number may be a shortened form of a printed one: 15.41 matches 15.41855845; it
   may not differ in a digit it shows). Numbers inside code spans, links, YAML blocks and
   equation tags (M18), and those listed in NOT_OUTPUTS below, are not quotes.
Exit 1 with one line per mismatch.
"""
import os
import re
import sys

# Numbers of the prose that are not program output (inputs, arithmetic, sizes of things).
NOT_OUTPUTS = {
    "0.33", "2.5", "0.01",  # not 3 significant digits anyway; kept for clarity
}

NUM = re.compile(r"(?<![\w.^−-])[-−]?\d+(?:\.\d+)?(?![\w])")


def collapse(s):
    return " ".join(s.split())


def in_order(pieces, text):
    at = 0
    for p in pieces:
        k = text.find(p, at)
        if k < 0:
            return False
        at = k + len(p)
    return True


def significant(tok):
    digits = tok.replace("−", "").replace("-", "").replace(".", "").replace(" ", "").lstrip("0")
    return len(digits)


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    tutorial, outdir = sys.argv[1], sys.argv[2]
    outputs = {}
    i = 0
    while os.path.exists(os.path.join(outdir, f"{i}.cmd")):
        with open(os.path.join(outdir, f"{i}.cmd")) as f:
            cmd = f.read().strip()
        with open(os.path.join(outdir, f"{i}.out"), errors="replace") as f:
            outputs[cmd] = f.read()
        i += 1
    all_numbers = set()
    for text in outputs.values():
        for m in re.finditer(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text):
            all_numbers.add(m.group(0).lstrip("-"))

    def printed(tok):
        t = tok.replace("−", "").replace("-", "").replace(" ", "")
        if t in all_numbers:
            return True
        # a shortened form: the printed number starts with the same digits, and the quote
        # is its truncation or its rounding
        for n in all_numbers:
            if "." in t and n.startswith(t):
                return True
            if "." in t and "." in n and len(n) > len(t) and n.split(".")[0] == t.split(".")[0]:
                decimals = len(t.split(".")[1])
                try:
                    if f"{float(n):.{decimals}f}" == t:
                        return True
                except ValueError:
                    pass
        return False

    failures = []
    with open(tutorial) as f:
        lines = f.read().split("\n")
    current = None  # the command whose output the next block quotes
    in_block = False
    block_kind = ""
    for no, line in enumerate(lines, 1):
        m = re.match(r"^ *\$ (tubecert .*)$", line)
        if m and not in_block:
            current = m.group(1).strip()
            if current not in outputs:
                failures.append(f"{tutorial}:{no}: the command `{current}` was not run")
                current = None
            continue
        if line.lstrip().startswith("```"):
            if not in_block:
                in_block, block_kind = True, line.lstrip()[3:].strip()
            else:
                in_block = False
                if block_kind == "" and current is not None:
                    current = None  # one block per command
            continue
        if in_block:
            if block_kind == "" and current is not None and line.strip():
                pieces = [collapse(p) for p in re.split(r"…|\.\.\.", line)]
                pieces = [p for p in pieces if p]
                if pieces and not any(in_order(pieces, collapse(o)) for o in outputs[current].split("\n")):
                    failures.append(f"{tutorial}:{no}: `{current}` does not print: {line.strip()}")
            continue
        # prose: drop code spans, links' targets and equation tags
        prose = re.sub(r"`[^`]*`", " ", line)
        prose = re.sub(r"\]\([^)]*\)", "]", prose)
        prose = re.sub(r"\(M\d+[a-z]?\)|M\d+[a-z]?", " ", prose)
        if line.startswith("    "):  # an indented code line
            continue
        for m in NUM.finditer(prose):
            tok = m.group(0).strip()
            if significant(tok) < 3 or tok in NOT_OUTPUTS:
                continue
            if not printed(tok):
                failures.append(f"{tutorial}:{no}: the number {tok} is not printed by any command of the page")
    for f_ in failures:
        print("FAIL  " + f_)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
