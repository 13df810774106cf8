#!/usr/bin/env python3
"""Size rules of docs/ARCHITECTURE.md: no file in lib/, cli/, bench/ over 600 lines, no function
over 80 lines (body, braces included) except the hot SIMD loops listed in ALLOWED.

Usage: scripts/check_sizes.py [ROOT]   (exit 1 and one line per violation when a rule is broken)
"""
import pathlib
import re
import sys

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 80
DIRS = ("lib", "cli", "bench")
SUFFIXES = {".h", ".cc", ".inl", ".py"}
# Hot SIMD loops kept whole on purpose (splitting them costs registers and speed): (file, name).
ALLOWED = {
}

CONTROL = re.compile(r"\b(if|for|while|switch|catch|do|else)\s*(\(|$)")
SCOPE = re.compile(r"\b(namespace|class|struct|enum|union)\b[^()]*$")


def strip(text):
    """Removes comments, string and character literals (keeping newlines)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            if c == '"' and i > 0 and text[i - 1] == "R":
                m = re.match(r'R"([^(]*)\(', text[i - 1:])
                end = text.find(")" + m.group(1) + '"', i) if m else -1
                j = n if end < 0 else end + len(m.group(1)) + 2
            else:
                j = i + 1
                while j < n and text[j] != c:
                    j += 2 if text[j] == "\\" else 1
                j += 1
            out.append(c + "\n" * text.count("\n", i, j) + c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(text):
    """Yields (name, first line, line count) of every function body in C++ text."""
    code = strip(text)
    stack = []  # (kind, name, line) per open brace
    head_start = 0
    line = 1
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c in ";":
            head_start = i + 1
        elif c == "{":
            head = code[head_start:i].strip()
            kind, name = "block", ""
            inside_function = any(k == "function" for k, _, _ in stack)
            if not inside_function and ")" in head and not CONTROL.search(head.split("\n")[-1]) \
                    and not SCOPE.search(head) and not head.rstrip().endswith("="):
                m = re.search(r"([~\w:]+|operator\S+)\s*\([^()]*(\([^()]*\)[^()]*)*\)[^()]*$", head)
                kind, name = "function", m.group(1) if m else "?"
            stack.append((kind, name, line))
            head_start = i + 1
        elif c == "}":
            if stack:
                kind, name, start = stack.pop()
                if kind == "function":
                    yield name, start, line - start + 1
            head_start = i + 1


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    bad = []
    for d in DIRS:
        for path in sorted((root / d).rglob("*")):
            if path.suffix not in SUFFIXES or not path.is_file():
                continue
            text = path.read_text(encoding="utf-8", errors="replace")
            rel = path.relative_to(root).as_posix()
            n = text.count("\n")
            if n > MAX_FILE_LINES:
                bad.append(f"{rel}: {n} lines (limit {MAX_FILE_LINES})")
            if path.suffix == ".py":
                continue
            for name, start, length in functions(text):
                if length > MAX_FUNCTION_LINES and (rel, name) not in ALLOWED:
                    bad.append(f"{rel}:{start}: function {name} has {length} lines "
                               f"(limit {MAX_FUNCTION_LINES})")
    for b in bad:
        print(b)
    print(f"check_sizes: {len(bad)} violation(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
