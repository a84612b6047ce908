"""Fails if the modules of a Rust crate use each other in a cycle.

For every module of each crate given (its ``src/`` directory), the child modules are the nodes
and "a file under child A names a path under child B" (``crate::b::...``, ``super::b::...``,
``use crate::{b, ...}``) is an edge: the rule import-linter's ``acyclic_siblings`` applies to the
Python package, for Rust. Comments are ignored; paths are read by pattern, which is enough for
the ``use`` and path styles this workspace writes (rustfmt-formatted); a path through a
re-export counts for the module that re-exports. Usage:
``python3 scripts/rust_module_cycles.py crates/*``; exit code 1 and the cycles if any.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.DOTALL)
PATH = re.compile(r"\b(crate|super)((?:::[A-Za-z_][A-Za-z0-9_]*)*)(::\{([^}]*)\})?")


def module_files(src: Path) -> dict[tuple[str, ...], Path]:
    """Module path (``()`` for the crate root) -> its file."""
    modules = {}
    for file in sorted(src.rglob("*.rs")):
        parts = file.relative_to(src).with_suffix("").parts
        if parts[-1] == "mod" or parts in (("lib",), ("main",)):
            parts = parts[:-1]
        modules[parts] = file
    return modules


def referenced_modules(
    module: tuple[str, ...], text: str, modules: set[tuple[str, ...]]
) -> set[tuple[str, ...]]:
    """The modules that the paths in ``text`` (the source of ``module``) name, each as the
    longest module prefix of the path."""
    found = set()
    for match in PATH.finditer(COMMENT.sub("", text)):
        base = () if match.group(1) == "crate" else module[:-1]
        prefix = base + tuple(p for p in match.group(2).split("::") if p)
        tails = [()]
        if match.group(4) is not None:
            tails = [(item.strip().split("::")[0],) for item in match.group(4).split(",")]
        for tail in tails:
            path = prefix + tuple(t for t in tail if t and t != "self")
            while path not in modules:
                path = path[:-1]
            found.add(path)
    return found


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(edges.get(node, ())):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return found


def crate_cycles(src: Path) -> list[str]:
    """One line per cycle among the children of any module of the crate in ``src``."""
    files = module_files(src)
    names = set(files)
    uses = {m: referenced_modules(m, f.read_text(), names) for m, f in files.items()}
    report = []
    for parent in sorted(names):
        depth = len(parent)
        edges: dict[str, set[str]] = {}
        for module, targets in uses.items():
            if len(module) <= depth or module[:depth] != parent:
                continue
            child = module[depth]
            for target in targets:
                if len(target) > depth and target[:depth] == parent and target[depth] != child:
                    edges.setdefault(child, set()).add(target[depth])
        for cycle in cycles(edges):
            where = "::".join(("crate", *parent))
            report.append(f"{src.parent.name}: {where}: {' <-> '.join(cycle)}")
    return report


def main(crates: list[str]) -> int:
    report = [line for crate in crates for line in crate_cycles(Path(crate) / "src")]
    for line in report:
        print(f"module cycle in {line}")
    print(f"rust module cycles: {len(report)} in {len(crates)} crates")
    return 1 if report else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
