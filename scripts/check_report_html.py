#!/usr/bin/env python3
"""Checks a report.html of `tubecert reproduce` without a browser (python3's html.parser).

    scripts/check_report_html.py REPORT.html

Exit 0 when the page is well-formed and complete, 1 with one line per problem otherwise:
  - every element is closed in order (HTML's void elements excepted; SVG elements may close
    themselves), nothing is left open;
  - every id is unique;
  - the page is one file: no script, no <link>, <img>, <iframe>, no src= and no href or url()
    that leaves the page (only "#id" references);
  - every in-page reference (href="#x", url(#x)) names an id of the page;
  - the verdict box (id="verdict") comes before the first section heading, and says PASS,
    FINDING or FAIL;
  - every <figure> holds exactly one <svg> (with exactly one <title>) and exactly one
    <figcaption>, and the caption's text does not appear again inside the SVG;
  - the sections come in the order of docs/evaluation.md ("The report page") and the
    collapsed check table (<details class="checks">, not open) is the last of them, with the
    status filter;
  - a print stylesheet (@media print) is present.
"""
import html.parser
import re
import sys

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
SECTION_ORDER = ["problem", "bounds", "disturbance", "sets", "comparison", "sublevel", "validation", "trajectories",
                 "figures", "timings", "checks"]


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack = []
        self.problems = []
        self.ids = {}
        self.refs = []
        self.order = []  # (kind, value) in document order: ("id", x), ("h2", x), ("details", attrs)
        self.figures = []  # one dict per <figure>
        self.figure = None
        self.svg_depth = 0
        self.in_title = False
        self.in_caption = False
        self.in_style = False
        self.style = ""
        self.verdict_word = None
        self.in_verdict_word = False

    def fail(self, text):
        self.problems.append(f"line {self.getpos()[0]}: {text}")

    def handle_starttag(self, tag, attrs, closes=False):
        a = dict(attrs)
        for k, v in attrs:
            if k == "id":
                self.ids[v] = self.ids.get(v, 0) + 1
                self.order.append(("id", v))
            if k == "src":
                self.fail(f"<{tag} src=…>: an external resource")
            if k == "href":
                if not (v or "").startswith("#"):
                    self.fail(f"<{tag} href=\"{v}\">: a link out of the page")
                else:
                    self.refs.append(v[1:])
            for m in re.finditer(r"url\(([^)]*)\)", v or ""):
                self.check_url(m.group(1))
        if tag in ("script", "link", "img", "iframe", "object", "embed"):
            self.fail(f"<{tag}>: not allowed in a self-contained page without scripts")
        if tag == "h2":
            self.order.append(("h2", a.get("id")))
        if tag == "details":
            self.order.append(("details", a))
        if tag == "figure":
            if self.figure is not None:
                self.fail("a <figure> inside a <figure>")
            self.figure = {"id": a.get("id"), "svgs": 0, "titles": 0, "captions": 0, "caption": "", "svg_text": ""}
        if tag == "svg":
            self.svg_depth += 1
            if self.figure is not None and self.svg_depth == 1:
                self.figure["svgs"] += 1
        if tag == "title" and self.svg_depth and self.figure is not None:
            self.figure["titles"] += 1
            self.in_title = True
        if tag == "figcaption":
            if self.figure is None:
                self.fail("<figcaption> outside a <figure>")
            else:
                self.figure["captions"] += 1
            self.in_caption = True
        if tag == "style":
            self.in_style = True
        if "word" in (a.get("class") or "").split():
            self.in_verdict_word = True
        if not closes and tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        if self.svg_depth == 0 and tag not in VOID:
            self.fail(f"<{tag}/> outside SVG: HTML elements do not close themselves")
        self.handle_starttag(tag, attrs, closes=True)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.fail(f"</{tag}> closes <{self.stack[-1] if self.stack else 'nothing'}>")
            if tag in self.stack:
                while self.stack and self.stack.pop() != tag:
                    pass
            return
        self.stack.pop()
        if tag == "svg":
            self.svg_depth -= 1
        if tag == "title":
            self.in_title = False
        if tag == "figcaption":
            self.in_caption = False
        if tag == "style":
            self.in_style = False
        if tag == "figure" and self.figure is not None:
            self.figures.append(self.figure)
            self.figure = None
        if self.in_verdict_word and tag == "div":
            self.in_verdict_word = False

    def handle_data(self, data):
        if self.in_style:
            self.style += data
            for m in re.finditer(r"url\(([^)]*)\)", data):
                self.check_url(m.group(1))
            if "@import" in data:
                self.fail("@import in the style sheet")
        if self.figure is not None:
            if self.in_caption:
                self.figure["caption"] += data
            elif self.svg_depth:
                self.figure["svg_text"] += data
        if self.in_verdict_word and self.verdict_word is None and data.strip():
            self.verdict_word = data.strip()

    def check_url(self, target):
        target = target.strip("'\" ")
        if not target.startswith("#"):
            self.fail(f"url({target}): a resource out of the page")
        else:
            self.refs.append(target[1:])


def check(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    p = Page()
    p.feed(text)
    p.close()
    problems = list(p.problems)
    if not text.startswith("<!DOCTYPE html>"):
        problems.append("the page does not start with <!DOCTYPE html>")
    if p.stack:
        problems.append(f"left open at the end: <{'> <'.join(p.stack)}>")
    for i, n in p.ids.items():
        if n > 1:
            problems.append(f"id \"{i}\" appears {n} times")
    for r in sorted(set(p.refs)):
        if r not in p.ids:
            problems.append(f"#{r} is referenced but no element has that id")
    # The verdict before the first section heading.
    first_h2 = next((i for i, (k, _) in enumerate(p.order) if k == "h2"), None)
    verdict = next((i for i, (k, v) in enumerate(p.order) if k == "id" and v == "verdict"), None)
    if verdict is None:
        problems.append("no verdict box (id=\"verdict\")")
    elif first_h2 is not None and verdict > first_h2:
        problems.append("the verdict box comes after the first section")
    if p.verdict_word not in ("PASS", "FINDING", "FAIL"):
        problems.append(f"the verdict box says {p.verdict_word!r}, not PASS, FINDING or FAIL")
    # Sections in order, the check table last and collapsed.
    h2 = [v for k, v in p.order if k == "h2"]
    known = [s for s in h2 if s in SECTION_ORDER]
    if known != sorted(known, key=SECTION_ORDER.index):
        problems.append(f"sections out of order: {known}")
    if not h2 or h2[-1] != "checks":
        problems.append(f"the last section is {h2[-1] if h2 else None!r}, not the check table")
    details = [a for k, a in p.order if k == "details"]
    if not any("checks" in (a.get("class") or "").split() for a in details):
        problems.append("no <details class=\"checks\"> holding the check table")
    for a in details:
        if "open" in a:
            problems.append("the check table's <details> is open by default")
    for f_ in ("filter-all", "filter-fail", "filter-finding", "filter-pass"):
        if f_ not in p.ids:
            problems.append(f"the check table has no status filter {f_}")
    # Figures: one SVG with one title, one caption, said once.
    if not p.figures:
        problems.append("no figure")
    for f in p.figures:
        name = f["id"] or "(a figure without id)"
        if f["svgs"] != 1:
            problems.append(f"{name}: {f['svgs']} <svg> elements")
        if f["titles"] != 1:
            problems.append(f"{name}: {f['titles']} <title> elements in its SVG")
        if f["captions"] != 1:
            problems.append(f"{name}: {f['captions']} <figcaption> elements")
        cap = " ".join(f["caption"].split())
        # The caption's sentences (past the "Figure k. Title." lead) must not repeat in the SVG.
        body = re.sub(r"^Figure \d+\.[^.]*\.\s*", "", cap)
        svg_text = " ".join(f["svg_text"].split())
        for sentence in re.split(r"(?<=[.;:])\s+", body):
            if len(sentence) >= 40 and sentence[:40] in svg_text:
                problems.append(f"{name}: its caption is repeated inside the SVG: \"{sentence[:40]}…\"")
                break
    if "@media print" not in p.style:
        problems.append("no print stylesheet (@media print)")
    return problems, p


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    problems, p = check(sys.argv[1])
    for line in problems:
        print(f"check_report_html: {sys.argv[1]}: {line}")
    if problems:
        return 1
    print(f"check_report_html: {sys.argv[1]}: well-formed; {len(p.ids)} unique ids, {len(p.figures)} figures each "
          f"captioned once, verdict {p.verdict_word}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
