#!/usr/bin/python3
"""Runs the ```python blocks of a Markdown file, in order, as one program (CTest
python.docs_example on docs/python.md): fails when there is none or when one fails.

    run_doc_blocks.py FILE.md
"""
import re
import sys


def main(argv):
    text = open(argv[1], encoding="utf-8").read()
    blocks = re.findall(r"^```python\n(.*?)^```$", text, flags=re.S | re.M)
    if not blocks:
        print(argv[1] + ": no ```python block", file=sys.stderr)
        return 1
    source = "\n".join(blocks)
    exec(compile(source, argv[1] + " (its python blocks)", "exec"), {"__name__": "__main__"})
    print(argv[1] + ": %d python block(s) ran" % len(blocks))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
