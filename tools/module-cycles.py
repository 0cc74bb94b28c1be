#!/usr/bin/env python3
"""Import cycles between the top-level modules of the jounce library (crates/jounce/src).

Every `crate::…` path (in `use` items and inline paths, grouped `crate::{a, b::c}` included) and
every `super::…` path that climbs out of a top-level module is an edge from the file's top-level
module to the module it names; names the crate root re-exports (`pub use error::ModelError` in
lib.rs) count as their defining module. Comments are ignored, test modules are not: a test of a
lower layer that uses a higher one is a cycle too. Cycles are the strongly connected components
with more than one module; each is printed with the `file:line` of its edges.

Usage: python3 tools/module-cycles.py [--graph] [SRC]   (SRC defaults to crates/jounce/src)
Exit status: 0 without cycles, 1 with, 2 on a usage error. Standard library only.
"""

import re
import sys
from pathlib import Path

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def strip_comments(text):
    """Blank out // and /* */ comments and string/char literals, keeping line numbers."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 8]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            end = n if end < 0 else end + 1 + len(hashes)
            out.append("\n" * text.count("\n", i, end))
            i = end
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append("\n" * text.count("\n", i, j + 1))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def module_path(src, file):
    parts = list(file.relative_to(src).with_suffix("").parts)
    if parts[-1] in ("mod", "lib"):
        parts.pop()
    return parts


def group_heads(text, start):
    """Top-level names in the `{…}` group that starts at text[start] == '{'."""
    depth, j, item, heads = 0, start, "", []
    while j < len(text):
        c = text[j]
        if c == "{":
            depth += 1
            if depth == 1:
                j += 1
                continue
        elif c == "}":
            depth -= 1
            if depth == 0:
                break
        if depth == 1 and c == ",":
            heads.append(item)
            item = ""
        elif depth >= 1:
            item += c
        j += 1
    heads.append(item)
    names = []
    for h in heads:
        m = re.match(r"\s*(" + IDENT + ")", h)
        if m:
            names.append(m.group(1))
    return names


def main(argv):
    graph_only = "--graph" in argv
    args = [a for a in argv if a != "--graph"]
    if len(args) > 1 or any(a.startswith("-") for a in args):
        print(__doc__, file=sys.stderr)
        return 2
    src = Path(args[0]) if args else Path(__file__).resolve().parent.parent / "crates/jounce/src"
    lib = strip_comments((src / "lib.rs").read_text())
    top = set(re.findall(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(" + IDENT + r")\s*;", lib, re.M))
    # Names the crate root re-exports: `pub use error::ModelError;`, `pub use model::{Model, X};`
    alias = {}
    for m in re.finditer(r"pub\s+use\s+(" + IDENT + r")::([^;]+);", lib):
        if m.group(1) in top:
            body = m.group(2).strip()
            names = group_heads(body, 0) if body.startswith("{") else [re.split(r"::|\s+as\s+", body)[-1].strip()]
            for name in names:
                alias[name] = m.group(1)

    edges = {}  # (from, to) -> [file:line]
    for file in sorted(src.rglob("*.rs")):
        mod = module_path(src, file)
        if not mod:
            continue
        here = mod[0]
        text = strip_comments(file.read_text())
        rel = file.relative_to(src.parent.parent.parent) if len(src.parts) >= 3 else file

        def add(target, pos):
            target = alias.get(target, target)
            if target in top and target != here:
                line = text.count("\n", 0, pos) + 1
                edges.setdefault((here, target), []).append(f"{rel}:{line}")

        for m in re.finditer(r"(?<![$\w])crate::", text):
            rest = m.end()
            if text.startswith("{", rest):
                for name in group_heads(text, rest):
                    add(name, m.start())
            else:
                nm = re.match(IDENT, text[rest:])
                if nm:
                    add(nm.group(0), m.start())
        for m in re.finditer(r"(?<![\w:])((?:super::)+)(" + IDENT + "|\\{)", text):
            ups = m.group(1).count("super::")
            # Climbing out of the top-level module names a sibling top-level module.
            if ups >= len(mod):
                if m.group(2) == "{":
                    for name in group_heads(text, m.start(2)):
                        add(name, m.start())
                else:
                    add(m.group(2), m.start())

    graph = {t: set() for t in top}
    for a, b in edges:
        graph[a].add(b)

    if graph_only:
        for a in sorted(graph):
            print(f"{a} -> {', '.join(sorted(graph[a])) or '(nothing)'}")
        return 0

    # Tarjan's strongly connected components.
    index, low, on, stack, sccs, counter = {}, {}, set(), [], [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            sccs.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    cycles = [c for c in sccs if len(c) > 1]
    if not cycles:
        print(f"module-cycles: no import cycles among {len(top)} top-level modules of {src}")
        return 0
    for comp in cycles:
        print(f"module-cycles: cycle among {', '.join(comp)}:")
        for a in comp:
            for b in comp:
                for where in edges.get((a, b), []):
                    print(f"  {a} -> {b}  ({where})")
    return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
