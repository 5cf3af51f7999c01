#!/usr/bin/env python3
"""Closure coverage of the corpus: for every closure of closures/catalog.json, the
number of manifest files that call it (comments and strings stripped; builtin
declarations are not calls). The 5- and 7-argument microfacet forms are counted
separately by their argument count.

    python3 shaders/coverage.py [--markdown] [--group local|shared|all]

Exits 1 if a catalog closure is called by no file of the group (default: local, the
project's own materials, which must cover the whole catalog on their own).
"""

import argparse
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CATALOG = os.path.join(HERE, "..", "closures", "catalog.json")

COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
STRING = re.compile(r'"(?:\\.|[^"\\])*"')
DECL = re.compile(r"closure\s+color\s+\w+\s*\([^;{]*\)\s*(\[\[[^\]]*\]\]|BUILTIN)\s*;")


def strip(text):
    text = COMMENT.sub(" ", text)
    text = STRING.sub('""', text)
    return DECL.sub(" ", text)


def call_args(text, start):
    """The top-level argument count of the call whose '(' is at text[start]."""
    depth, count, i = 0, 0, start
    saw_any = False
    while i < len(text):
        c = text[i]
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
            if depth == 0:
                return count + 1 if saw_any else 0
        elif c == "," and depth == 1:
            count += 1
        elif not c.isspace() and depth >= 1:
            saw_any = True
        i += 1
    return -1


def closure_keys(catalog):
    """(display key, name, arity or None) for every catalog entry."""
    keys = []
    for c in catalog["closures"]:
        if c["name"] == "microfacet":
            n = len(c["params"])
            keys.append(("microfacet (%d args)" % n, "microfacet", n))
        else:
            keys.append((c["name"], c["name"], None))
    return keys


def count(paths, keys):
    files = {k[0]: 0 for k in keys}
    for path in paths:
        with open(os.path.join(HERE, path), encoding="utf-8", errors="replace") as f:
            text = strip(f.read())
        for key, name, arity in keys:
            found = False
            for m in re.finditer(r"\b%s\s*\(" % re.escape(name), text):
                if arity is None or call_args(text, m.end() - 1) == arity:
                    found = True
                    break
            files[key] += found
    return files


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--group", choices=["local", "shared", "all"], default="local")
    args = ap.parse_args()
    with open(CATALOG, encoding="utf-8") as f:
        catalog = json.load(f)
    with open(os.path.join(HERE, "manifest.txt"), encoding="utf-8") as f:
        manifest = [l.strip() for l in f if l.strip()]
    local = [p for p in manifest if not p.startswith("../")]
    shared = [p for p in manifest if p.startswith("../")]
    keys = closure_keys(catalog)
    sections = {c["name"]: c["section"] for c in catalog["closures"]}
    cl, cs = count(local, keys), count(shared, keys)
    if args.markdown:
        print("| closure | section | own materials (%d) | shared corpus (%d) |" % (len(local), len(shared)))
        print("|---|---|---|---|")
        for key, name, _ in keys:
            print("| `%s` | %s | %d | %d |" % (key, sections[name], cl[key], cs[key]))
    else:
        for key, name, _ in keys:
            print("%-34s %-10s %5d %5d" % (key, sections[name], cl[key], cs[key]))
    chosen = {"local": cl, "shared": cs, "all": {k: cl[k] + cs[k] for k in cl}}[args.group]
    missing = [k for k in chosen if chosen[k] == 0]
    if missing:
        print("not covered (%s): %s" % (args.group, ", ".join(missing)), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
