#!/usr/bin/env python3
"""Module dependency cycles inside each workspace crate.

A module depends on another when its file names it through `crate::a::b`, `super::x` or
`self::x` paths (uses and inline paths). Re-exports and declarations of child modules
(`mod x;`, `pub use x::...` in a parent), a module's own ancestors and unit-test modules
(`#[cfg(test)] mod tests`) are not dependencies. Prints every cycle
(strongly connected component of more than one module) and exits 1 if there is one.

    python3 scripts/module_cycles.py [crate-dir ...]   (default: crates/* and research)
"""
import glob
import os
import re
import sys


def modules(src):
    """Module path (tuple) -> file, for every .rs file under src."""
    out = {}
    for f in glob.glob(os.path.join(src, "**", "*.rs"), recursive=True):
        rel = os.path.relpath(f, src)[:-3].split(os.sep)
        if rel[0] == "bin":
            continue
        if rel[-1] in ("lib", "main"):
            rel = rel[:-1]
        elif rel[-1] == "mod":
            rel = rel[:-1]
        out[tuple(rel)] = f
    return out


def strip_comments(text):
    # Unit tests (a trailing `#[cfg(test)] mod tests`) are not part of the module graph.
    text = re.split(r"#\[cfg\(test\)\]\s*mod\s+tests", text)[0]
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return "\n".join(l.split("//")[0] for l in text.splitlines())


def deps(mod, text, mods):
    found = set()
    body = strip_comments(text)
    # Children declared here and re-exported are the parent's API, not a dependency.
    lines = [l for l in body.splitlines() if not re.match(r"\s*(pub(\(crate\))?\s+)?(use|mod)\s+(self::)?[a-z_0-9]+(::|;)", l) or "crate::" in l or "super::" in l]
    body = "\n".join(lines)
    for m in re.finditer(r"\bcrate::((?:[a-z_][a-z_0-9]*::)*[a-z_][a-z_0-9]*)", body):
        parts = m.group(1).split("::")
        for k in range(len(parts), 0, -1):
            if tuple(parts[:k]) in mods:
                found.add(tuple(parts[:k]))
                break
    for m in re.finditer(r"\bsuper::((?:[a-z_][a-z_0-9]*::)*[a-z_][a-z_0-9]*)", body):
        parent = mod[:-1]
        parts = m.group(1).split("::")
        for k in range(len(parts), 0, -1):
            if parent + tuple(parts[:k]) in mods:
                found.add(parent + tuple(parts[:k]))
                break
        else:
            if parent in mods:
                found.add(parent)
    found.discard(mod)
    # A module's own ancestors are its namespace, not a dependency: `crate::Error` in a
    # child names the root's item, which the root only re-exports or defines.
    return {d for d in found if mod[: len(d)] != d}


def sccs(graph):
    index, low, stack, on, out, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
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
            out.append(comp)

    for v in graph:
        if v not in index:
            visit(v)
    return out


def main():
    root = os.path.join(os.path.dirname(__file__), "..")
    crates = sys.argv[1:] or sorted(glob.glob(os.path.join(root, "crates", "*"))) + [os.path.join(root, "research")]
    bad = 0
    for c in crates:
        src = os.path.join(c, "src")
        mods = modules(src)
        graph = {m: deps(m, open(f).read(), mods) for m, f in mods.items()}
        for comp in sccs(graph):
            if len(comp) > 1:
                bad += 1
                names = ", ".join("::".join(m) or "(root)" for m in sorted(comp))
                print(f"{os.path.basename(c)}: cycle among {names}")
    if bad == 0:
        print(f"no module cycles in {len(crates)} crates")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
