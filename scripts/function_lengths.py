#!/usr/bin/env python3
"""Lists the functions longer than a limit (default 150 lines) in the project's C++ sources.

A function is a brace block opened by a line '{' at column 0 after a line holding '(' (the
project's style: return type, name and parameters, then the braces on lines of their own).
Usage: scripts/function_lengths.py [limit] [folder ...]  (default folders: the modules and tools)
"""
import os
import re
import sys

FOLDERS = ["common", "features", "surface", "registration", "simulation", "visualization", "tools", "doc/example"]


def functions(path):
    lines = open(path, encoding="utf-8", errors="replace").read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].rstrip() == "{":
            j = i - 1
            while j >= 0 and not lines[j].strip():
                j -= 1
            signature = " ".join(l.strip() for l in lines[max(0, j - 2):j + 1])
            end = i + 1
            while end < len(lines) and lines[end].rstrip() != "}" and not lines[end].startswith("};"):
                end += 1
            if "(" in lines[j] or (j > 0 and "(" in lines[j - 1]):
                name = re.findall(r"([~\w:]+)\s*\(", signature)
                yield (name[-1] if name else signature[:60]), i + 1, end - i + 1
            i = end
        i += 1


def main():
    args = sys.argv[1:]
    limit = int(args.pop(0)) if args and args[0].isdigit() else 150
    folders = args or FOLDERS
    rows = []
    for folder in folders:
        for root, _, files in os.walk(folder):
            for f in files:
                if f.endswith((".cpp", ".h", ".hpp")):
                    path = os.path.join(root, f)
                    rows += [(n, path, line, name) for name, line, n in functions(path) if n > limit]
    for n, path, line, name in sorted(rows, reverse=True):
        print(f"{n:5d}  {path}:{line}  {name}")
    print(f"{len(rows)} function(s) over {limit} lines")


if __name__ == "__main__":
    main()
