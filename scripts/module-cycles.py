#!/usr/bin/env python3
"""Module cycles: no two modules of one crate of the workspace may import each other,
directly or through others (docs/design.md, section 1).

For each crate of the workspace (its library and its binaries, each a crate root), the
module tree is read from the `mod` declarations; a module is a file (inline modules such as
`mod tests` belong to their file). Module A depends on module B when A's code names an item
of B: a `use` of it, or a path `crate::...`, `super::...`, `self::...` or through a module
A imported or declared. A name re-exported with `pub use` resolves to the module that
defines it, so a parent that re-exports its children (a facade) is not itself a step of
the path; a `pub use` is an edge only when it re-exports from outside the module's own
subtree. Comments, doc links and string literals are not code. Any strongly connected
component of two or more modules is a cycle: it is printed with the lines making each
edge, and the exit code is 1.

Usage: scripts/module-cycles.py [--edges] [ROOT]  (ROOT: the workspace, default: this
script's repository). `--edges` also prints every edge.
"""

import re
import sys
import tomllib
from pathlib import Path

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
ITEM_RE = re.compile(
    r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:(?:unsafe|const|async|extern\s+\"C\")\s+)*"
    r"(?:fn|struct|enum|union|trait|type|const|static|mod)\s+(?:mut\s+)?(" + IDENT + ")"
)
MACRO_RE = re.compile(r"^\s*macro_rules!\s*(" + IDENT + ")")


def strip(src):
    """The source with comments and string/char literals blanked (lines kept)."""
    out = []
    i, n = 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
            i = j
            continue
        if src.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if src.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif src.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", src[i:j]))
            i = j
            continue
        m = re.match(r'b?r(#*)"', src[i:i + 10])
        if m and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            end = '"' + m.group(1)
            j = src.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append('""' + re.sub(r"[^\n]", " ", src[i:j])[2:])
            i = j
            continue
        if c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == "\\" else 1
            out.append('""' + re.sub(r"[^\n]", " ", src[i + 1:j]))
            i = j + 1
            continue
        if c == "'":
            m = re.match(r"'(\\.[^']*|[^\\'])'", src[i:i + 12])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
                continue
        out.append(c)
        i += 1
    return "".join(out)


def split_top(s, sep=","):
    parts, depth, cur = [], 0, []
    for ch in s:
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        if ch == sep and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return [p.strip() for p in parts if p.strip()]


def expand_use(tree):
    """`a::{b, c::{d, self}}` -> [(['a','b'], 'b'), (['a','c','d'], 'd'), (['a','c'], 'c')]."""
    tree = re.sub(r"\s+", "", tree)
    m = re.match(r"^(.*?)\{(.*)\}$", tree)
    if m and (m.group(1) == "" or m.group(1).endswith("::")):
        prefix = [p for p in m.group(1).split("::") if p]
        out = []
        for part in split_top(m.group(2)):
            for path, alias in expand_use(part):
                if path == ["self"]:
                    out.append((prefix, prefix[-1] if prefix else None))
                else:
                    out.append((prefix + path, alias))
        return out
    path = tree.split("::")
    return [(path, path[-1])]


class Crate:
    def __init__(self, name, root):
        self.name = name
        self.root = root
        self.files = {}  # module path (tuple) -> file
        self.children = {}  # module path -> set of child names (file and inline modules)
        self.items = {}  # module path -> set of item names defined there
        self.reexports = {}  # module path -> {name: absolute path}
        self.globs = {}  # module path -> [absolute module paths re-exported with *]
        self.uses = {}  # module path -> [(line, kind, segments relative to file module)]
        self.load((), root)

    def load(self, mpath, file):
        self.files[mpath] = file
        src = strip(file.read_text())
        lines = src.split("\n")
        # Inline modules: track `mod name {` blocks so that `super` inside them resolves.
        self.children.setdefault(mpath, set())
        self.items.setdefault(mpath, set())
        self.reexports.setdefault(mpath, {})
        self.globs.setdefault(mpath, [])
        self.uses.setdefault(mpath, [])
        stack = []  # (name, depth at open)
        depth = 0
        joined = ""
        pending_use = None
        for no, line in enumerate(lines, 1):
            inline = tuple(name for name, _ in stack)
            if pending_use is not None:
                pending_use[1] += " " + line
                if ";" in line:
                    self.add_use(mpath, inline, pending_use[0], pending_use[1])
                    pending_use = None
            else:
                m = re.match(r"^\s*(pub(?:\([^)]*\))?\s+)?use\s+(.*)$", line)
                if m:
                    text = m.group(2)
                    if ";" in text:
                        self.add_use(mpath, inline, no, (m.group(1) or "") + "use " + text)
                    else:
                        pending_use = [no, (m.group(1) or "") + "use " + text]
            m = re.match(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(" + IDENT + r")\s*;", line)
            if m and not stack:
                child = m.group(1)
                self.children[mpath].add(child)
                base = file.parent if file.name in ("mod.rs", "lib.rs", "main.rs") else file.with_suffix("")
                cand = [base / f"{child}.rs", base / child / "mod.rs"]
                found = next((c for c in cand if c.exists()), None)
                if found is None:
                    raise SystemExit(f"{file}:{no}: module {child} has no file")
                self.load(mpath + (child,), found)
            m = re.match(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(" + IDENT + r")\s*\{", line)
            if m:
                if not stack:
                    self.children[mpath].add(m.group(1))
                stack.append((m.group(1), depth))
            elif not stack:
                m = ITEM_RE.match(line) or MACRO_RE.match(line)
                if m:
                    self.items[mpath].add(m.group(1))
            # Paths in code.
            if not re.match(r"^\s*(pub(\([^)]*\))?\s+)?use\s", line) and pending_use is None:
                for pm in re.finditer(r"(?<![A-Za-z0-9_:$])((?:" + IDENT + r"::)+" + IDENT + ")", line):
                    segs = pm.group(1).split("::")
                    self.uses[mpath].append((no, "path", inline, segs))
            depth += line.count("{") - line.count("}")
            while stack and depth <= stack[-1][1]:
                stack.pop()

    def add_use(self, mpath, inline, no, text):
        m = re.match(r"^(pub(?:\([^)]*\))?\s+)?use\s+(.*?);", text.strip(), re.S)
        if not m:
            return
        public = bool(m.group(1)) and not inline
        body = m.group(2)
        # Keep `as` renames: `a::b as c`.
        body = re.sub(r"\s+as\s+(" + IDENT + ")", r"@\1", body)
        for path, alias in expand_use(body):
            last = path[-1]
            if "@" in last:
                last, alias = last.split("@")
                path = path[:-1] + [last]
            kind = "pub use" if public else "use"
            self.uses[mpath].append((no, kind, inline, path, alias))

    # --- resolution ---
    def absolute(self, mpath, inline, segs, aliases):
        """The path made absolute from the crate root, or None if it leaves the crate."""
        here = list(mpath) + list(inline)
        first = segs[0]
        if first == "crate":
            return list(segs[1:])
        if first in ("self", "super"):
            cur = here
            rest = list(segs)
            while rest and rest[0] in ("self", "super"):
                if rest[0] == "super":
                    cur = cur[:-1]
                rest = rest[1:]
            return cur + rest
        if first in aliases:
            return aliases[first] + list(segs[1:])
        # A child module of the current (inline) module named bare.
        if not inline and first in self.children.get(mpath, ()):
            return list(mpath) + list(segs)
        return None

    def resolve(self, path, seen=None):
        """The file module that defines what `path` names (walking re-exports)."""
        seen = seen or set()
        cur = ()
        for i, seg in enumerate(path):
            if cur + (seg,) in self.files:
                cur = cur + (seg,)
                continue
            # `seg` is an item of `cur` (or an inline module of its file).
            rex = self.reexports.get(cur, {})
            key = (cur, seg)
            if seg in rex and key not in seen:
                seen.add(key)
                return self.resolve(rex[seg] + path[i + 1:], seen)
            if seg not in self.items.get(cur, ()) and seg not in self.children.get(cur, ()):
                for g in self.globs.get(cur, []):
                    if (tuple(g), seg) in seen:
                        continue
                    seen.add((tuple(g), seg))
                    r = self.resolve(list(g) + path[i:], seen)
                    if r is not None and r != tuple(g):
                        return r
            return cur
        return cur

    def graph(self):
        # First pass: aliases and re-exports of each module.
        aliases = {}
        for mpath, uses in self.uses.items():
            al = {}
            for u in uses:
                if u[1] in ("use", "pub use") and not u[2]:
                    no, kind, inline, path, alias = u
                    ab = self.absolute(mpath, inline, path, {})
                    if ab is None:
                        continue
                    if path[-1] == "*":
                        if kind == "pub use":
                            self.globs[mpath].append(ab[:-1])
                        continue
                    if alias and alias != "self":
                        al[alias] = ab
                        if kind == "pub use":
                            self.reexports[mpath][alias] = ab
            aliases[mpath] = al
        edges = {}
        for mpath, uses in self.uses.items():
            for u in uses:
                no, kind, inline = u[0], u[1], u[2]
                segs = u[3]
                ab = self.absolute(mpath, inline, segs, aliases[mpath] if not inline else {**aliases[mpath]})
                if ab is None:
                    continue
                if segs[-1] == "*":
                    ab = ab[:-1]
                target = self.resolve(ab)
                if target == mpath:
                    continue
                if kind == "pub use" and target[: len(mpath)] == mpath:
                    continue  # a facade re-exporting its own subtree
                edges.setdefault((mpath, target), []).append(no)
        return edges


def sccs(nodes, succ):
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in succ.get(v, ()):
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

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            visit(v)
    return out


def crate_roots(ws):
    manifest = tomllib.loads((ws / "Cargo.toml").read_text())
    for member in manifest["workspace"]["members"]:
        d = ws / member
        m = tomllib.loads((d / "Cargo.toml").read_text())
        name = m["package"]["name"]
        lib = m.get("lib", {}).get("path", "src/lib.rs")
        if (d / lib).exists():
            yield f"{name} (lib)", d / lib
        bins = m.get("bin", [])
        if not bins and (d / "src/main.rs").exists():
            bins = [{"name": name, "path": "src/main.rs"}]
        for b in bins:
            yield f"{b.get('name', name)} (bin)", d / b.get("path", "src/main.rs")


def name(mpath):
    return "crate" + "".join("::" + s for s in mpath)


def main(argv):
    show = "--edges" in argv
    rest = [a for a in argv if a != "--edges"]
    ws = Path(rest[0]) if rest else Path(__file__).resolve().parent.parent
    bad = 0
    total_modules = total_edges = 0
    for label, root in crate_roots(ws):
        c = Crate(label, root)
        edges = c.graph()
        total_modules += len(c.files)
        total_edges += len(edges)
        succ = {}
        for (a, b) in edges:
            succ.setdefault(a, set()).add(b)
        if show:
            for (a, b), lines in sorted(edges.items()):
                print(f"{label}: {name(a)} -> {name(b)}  ({c.files[a].relative_to(ws)}:{lines[0]})")
        for comp in sccs(sorted(c.files), succ):
            if len(comp) < 2:
                continue
            bad += 1
            members = set(comp)
            print(f"cycle in {label}: " + ", ".join(name(m) for m in sorted(comp)))
            for (a, b), lines in sorted(edges.items()):
                if a in members and b in members:
                    where = ", ".join(str(n) for n in lines[:5])
                    print(f"  {name(a)} -> {name(b)}  ({c.files[a].relative_to(ws)}: line {where})")
    print(f"{total_modules} modules, {total_edges} edges, {bad} cycles")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
