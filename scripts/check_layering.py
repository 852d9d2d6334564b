#!/usr/bin/python3
"""Holds the library's layering and vocabulary (docs/design.md, "Layers"); run by ctest.

Layers, lowest first. A file of a module (include/scanbound/M.hpp, src/M.cpp, src/M/*) may include the
public header of another module only when that module's rank is strictly lower: equal ranks are
independent of each other, and nothing includes upward. src/detail/ holds internals of the modules
below the analyses: a detail file takes the rank of the highest public header it includes (directly or
through other detail headers), may be included only by files of at least that rank, never by a public
header, and defines nothing in the public namespace (only scanbound::detail).

Vocabulary: the library names its own fields in errors and messages, never a command-line flag, so no
string literal in src/ or include/ contains a flag ("--name"). src/paper.cpp is exempt: its claims table
lists the command that reproduces each claim, which is CLI text on purpose.

Exit 0 when everything holds; otherwise every violation is printed, one per line, and the exit is 1.
"""
import pathlib
import re
import sys

RANK = {
    "error": 0, "version": 0,
    "units": 1, "measure": 1, "budget": 1, "finite": 1,
    "io": 2, "gaps": 2,
    "probe": 3, "x3p": 3,
    "surface": 4, "motion": 4, "signal": 4,
    "filter": 5, "local_model": 5,
    "deviation": 6, "spectrum": 6,
    "simulate": 7,
    "analysis": 8, "identify": 8, "sphere": 8, "bounds": 8, "roundness": 8, "compare": 8, "compensate": 8, "contact": 8,
    "plan": 9,
    "plot": 10, "json": 10,
    "paper": 11,
    "report": 12,
    "scanbound": 13,  # the umbrella header
}
# Implementation files whose module is not their file name.
FILE_MODULE = {"plot_figures": "plot"}

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)
STRING = re.compile(r'"((?:[^"\\\n]|\\.)*)"')
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]*")


def module_of(path, root):
    rel = path.relative_to(root)
    parts = rel.parts
    if parts[0] == "include":
        return pathlib.Path(parts[-1]).stem.replace(".hpp", "")
    if parts[0] == "src" and len(parts) == 2:
        stem = pathlib.Path(parts[1]).stem
        return FILE_MODULE.get(stem, stem)
    if parts[0] == "src" and len(parts) >= 3:
        return parts[1]  # src/plan/*, src/identify/*, src/detail/*
    return None


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent).resolve()
    files = sorted(list((root / "include/scanbound").glob("*.hpp")) + list((root / "include/scanbound").glob("*.hpp.in"))
                   + [p for p in (root / "src").rglob("*") if p.suffix in (".cpp", ".hpp")])
    problems = []
    includes = {}
    for f in files:
        includes[f] = INCLUDE.findall(f.read_text(encoding="utf-8"))

    def resolve(f, inc):
        if inc.startswith("scanbound/"):
            return ("public", inc[len("scanbound/"):].split(".")[0])
        for base in (f.parent, root / "src"):
            cand = (base / inc).resolve()
            if cand.exists():
                return ("file", cand)
        return ("unknown", inc)

    # Rank of each detail file: the highest public header it reaches through detail files.
    detail_rank = {}

    def rank_of_detail(f, seen=()):
        if f in detail_rank:
            return detail_rank[f]
        r = 0
        for inc in includes.get(f, []):
            kind, what = resolve(f, inc)
            if kind == "public":
                r = max(r, RANK.get(what, 0))
            elif kind == "file" and what in includes and what not in seen and module_of(what, root) == "detail":
                r = max(r, rank_of_detail(what, seen + (f,)))
        detail_rank[f] = r
        return r

    for f in files:
        mod = module_of(f, root)
        rel = f.relative_to(root)
        if mod != "detail" and mod not in RANK:
            problems.append(f"{rel}: module '{mod}' has no layer: add it to RANK in scripts/check_layering.py "
                            "and to the layer picture in docs/design.md")
            continue
        own = rank_of_detail(f) if mod == "detail" else RANK[mod]
        public_header = rel.parts[0] == "include"
        for inc in includes[f]:
            kind, what = resolve(f, inc)
            if kind == "public":
                if what not in RANK:
                    problems.append(f"{rel}: includes scanbound/{what}.hpp, which has no layer")
                elif mod == "detail":
                    continue  # its rank is what it includes
                elif what != mod and RANK[what] >= own:
                    problems.append(f"{rel}: layer {mod} (rank {own}) includes scanbound/{what}.hpp "
                                    f"(rank {RANK[what]}): a module includes only lower layers")
            elif kind == "file":
                tmod = module_of(what, root)
                if public_header:
                    problems.append(f"{rel}: public header includes the internal header {inc}")
                elif tmod == "detail" and mod != "detail" and rank_of_detail(what) > own:
                    problems.append(f"{rel}: layer {mod} (rank {own}) includes {inc}, which needs rank "
                                    f"{rank_of_detail(what)}")
                elif tmod not in ("detail", mod):
                    problems.append(f"{rel}: includes {inc}, an internal header of module {tmod}")
        text = f.read_text(encoding="utf-8")
        if mod == "detail" and f.suffix == ".cpp":
            code = strip_comments(text)
            for m in re.finditer(r"namespace\s+([\w:]+)\s*\{", code):
                if m.group(1) == "scanbound":
                    problems.append(f"{rel}: defines in namespace scanbound: src/detail defines only scanbound::detail "
                                    "(public API belongs to its module's source)")
        if rel.as_posix() != "src/paper.cpp":
            for lineno, line in enumerate(strip_comments(text).split("\n"), 1):
                for s in STRING.findall(line):
                    for flag in FLAG.findall(s):
                        problems.append(f"{rel}:{lineno}: string names the flag {flag}: the library names its "
                                        "fields (the CLI maps them to flags)")
    for p in problems:
        print(p)
    print(f"check_layering: {len(files)} files, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
