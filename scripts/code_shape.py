#!/usr/bin/env python3
"""The shape of the code in src/: how long its functions are, whether any
two files import each other (directly or round a loop), and how many
constants sit outside the targets module. CI runs it; it exits 1 when a
limit is broken.

    python3 scripts/code_shape.py [--list]

Limits: no function outside test code longer than 90 lines, at most 5
longer than 60, no file-level import cycle. `--list` prints every
function over 60 lines and every constant. Needs only Python 3.
"""

import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "src")
LONGEST = 90
LONG = 60
MOST_LONG = 5
TARGETS = {"src/reparam/targets.rs", "src/targets.rs"}


def strip(text):
    """The text with comments, strings and chars blanked (lines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", text[i:i + 4]):
            m = re.match(r"'(\\.|[^\\'])'", text[i:])
            out.append(" " * len(m.group(0)))
            i += len(m.group(0))
        else:
            out.append(c)
            i += 1
    return "".join(out)


def test_spans(code):
    """Line ranges of `#[cfg(test)]` items (their braces), 0-based."""
    spans = []
    lines = code.split("\n")
    for k, line in enumerate(lines):
        if "#[cfg(test)]" in line:
            start = sum(len(l) + 1 for l in lines[:k])
            brace = code.find("{", start)
            semi = code.find(";", start)
            if brace < 0 or (0 <= semi < brace):
                continue
            end = match(code, brace)
            spans.append((k, code.count("\n", 0, end)))
    return spans


def match(code, brace):
    depth = 0
    for j in range(brace, len(code)):
        if code[j] == "{":
            depth += 1
        elif code[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(code) - 1


def functions(path, code):
    """(name, first line, lines) of every fn with a body outside tests."""
    tests = test_spans(code)
    out = []
    for m in re.finditer(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)", code):
        line = code.count("\n", 0, m.start())
        if any(a <= line <= b for a, b in tests):
            continue
        # the body: the first `{` after the signature, unless a `;` ends it
        k = m.end()
        depth = 0
        while k < len(code):
            ch = code[k]
            if ch in "(<[":
                depth += 1
            elif ch in ")>]":
                depth -= 1
            elif ch == ";" and depth <= 0:
                k = -1
                break
            elif ch == "{" and depth <= 0:
                break
            k += 1
        if k < 0 or k >= len(code):
            continue
        end = match(code, k)
        first = code.count("\n", 0, m.start())
        last = code.count("\n", 0, end)
        out.append((m.group(1), first + 1, last - first + 1))
    return out


def module_of(rel):
    """The module path of a file under src/ ("reparam::channel")."""
    p = rel[len("src/"):-len(".rs")]
    parts = p.split("/")
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return "::".join(parts)


def imports(rel, code, modules):
    """The modules (files) `rel` names through `crate::` or `super::`."""
    me = module_of(rel).split("::") if module_of(rel) else []
    found = set()
    for m in re.finditer(r"\b(crate|super)((?:::[A-Za-z_][A-Za-z0-9_]*)+)", code):
        names = m.group(2).split("::")[1:]
        if m.group(1) == "crate":
            base = []
        else:
            base = me[:-1]
            # `super::super::x`
            while names and names[0] == "super":
                base = base[:-1]
                names = names[1:]
        path = base + names
        # the longest prefix that is a module (file)
        for k in range(len(path), 0, -1):
            cand = "::".join(path[:k])
            if cand in modules:
                if cand != module_of(rel):
                    found.add(cand)
                break
    # `use super::{a, b}` groups
    for m in re.finditer(r"\b(crate|super)::\{([^}]*)\}", code):
        base = [] if m.group(1) == "crate" else me[:-1]
        for item in m.group(2).split(","):
            name = item.strip().split("::")[0].strip()
            cand = "::".join(base + [name]) if name else ""
            if cand in modules and cand != module_of(rel):
                found.add(cand)
    return found


def cycles(graph):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in graph:
        if v not in index:
            visit(v)
    return out


def main():
    listing = "--list" in sys.argv
    files = {}
    for d, _, names in os.walk(SRC):
        for name in names:
            if name.endswith(".rs"):
                full = os.path.join(d, name)
                rel = os.path.relpath(full, ROOT).replace(os.sep, "/")
                with open(full, encoding="utf-8") as f:
                    files[rel] = strip(f.read())
    modules = {module_of(r): r for r in files}
    fns, consts, graph = [], [], {}
    for rel, code in sorted(files.items()):
        fns += [(n, rel, line, size) for n, line, size in functions(rel, code)]
        tests = test_spans(code)
        for m in re.finditer(r"(?m)^\s*(?:pub(?:\([^)]*\))?\s+)?const\s+([A-Z][A-Z0-9_]*)\s*:", code):
            line = code.count("\n", 0, m.start())
            if not any(a <= line <= b for a, b in tests) and rel not in TARGETS:
                consts.append((m.group(1), rel, line + 1))
        # a module's children are its own, not imports
        graph[module_of(rel)] = {
            i for i in imports(rel, code, modules)
            if not i.startswith(module_of(rel) + "::") or module_of(rel) == ""
        }
    # the crate root re-exports; it is no file-level import of the others
    graph.pop("", None)
    for v in graph.values():
        v.discard("")
    fns.sort(key=lambda f: -f[3])
    long = [f for f in fns if f[3] > LONG]
    loops = cycles(graph)
    print(f"functions: {len(fns)}; longest: {fns[0][3]} lines ({fns[0][0]}, {fns[0][1]}:{fns[0][2]})")
    print(f"over {LONG} lines: {len(long)} (limit {MOST_LONG}); over {LONGEST}: "
          f"{sum(1 for f in fns if f[3] > LONGEST)} (limit 0)")
    print(f"constants outside the targets module: {len(consts)} in "
          f"{len({c[1] for c in consts})} files")
    print(f"file-level import cycles: {len(loops)}")
    for c in loops:
        print("  " + " <-> ".join(c))
    if listing:
        for n, rel, line, size in long:
            print(f"  {size:4d}  {n}  {rel}:{line}")
        for n, rel, line in consts:
            print(f"  const {n}  {rel}:{line}")
    bad = loops or fns[0][3] > LONGEST or len(long) > MOST_LONG
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
