"""Runs every ```python block of docs/python.md, in order and in one namespace (a block may use
what an earlier one defined), in the lab folder of make_lab.py (RIGTWIN_LAB: lab.db and
hertz_collision.toml are there), so the page's examples are the module's real behaviour.

Usage: test_docs.py docs/python.md
"""
import os
import pathlib
import re
import sys
import traceback


def blocks(text):
    return [m.group(1) for m in re.finditer(r"^```python\n(.*?)^```", text, re.S | re.M)]


def main():
    page = pathlib.Path(sys.argv[1]).resolve()
    code = blocks(page.read_text())
    if len(code) < 5:
        sys.exit(f"{page}: expected at least 5 python blocks, found {len(code)}")
    os.chdir(os.environ["RIGTWIN_LAB"])
    namespace = {"__name__": "__docs__"}
    for i, block in enumerate(code, 1):
        line = page.read_text().count("\n", 0, page.read_text().index(block)) + 1
        try:
            exec(compile(block, f"{page.name}:{line} (block {i})", "exec"), namespace)
        except Exception:
            traceback.print_exc()
            sys.exit(f"{page.name}: python block {i} (line {line}) failed")
    print(f"{page.name}: {len(code)} python blocks ran")


if __name__ == "__main__":
    main()
