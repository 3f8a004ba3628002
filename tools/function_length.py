#!/usr/bin/python3
"""Lists the functions longer than LIMIT lines in the C and C++ sources below each ROOT
(CONTRIBUTING.md, "Functions"), and exits 1 when there is one without a reason: a comment line
starting with `// long:` right above its signature. A function is a definition that starts in
column 0 (clang-format puts every namespace-scope definition there) and ends at the next line
that is a lone `}`; its length counts both lines.

    tools/function_length.py LIMIT ROOT...
"""
import os
import re
import sys

STARTS = ('}', '#', '/', '*', 'namespace', 'using', 'template', 'class ', 'struct ', 'enum',
          'extern', 'typedef', 'static_assert')


def definitions(lines):
    """(first line, last line, name, reason) of each function defined at namespace scope."""
    i = 0
    while i < len(lines):
        line = lines[i]
        if line and not line[0].isspace() and not line.startswith(STARTS):
            j, sig = i, line
            while not sig.rstrip().endswith(('{', ';', '}')) and j + 1 < len(lines) and j - i < 12:
                j += 1
                sig += ' ' + lines[j].strip()
            head = sig.split('(')[0]
            if sig.rstrip().endswith('{') and '(' in sig and '=' not in head:
                k = j + 1
                while k < len(lines) and lines[k] != '}':
                    k += 1
                name = re.sub(r'\s+', ' ', head).strip().split(' ')[-1]
                reason = i > 0 and lines[i - 1].lstrip().startswith('// long:')
                yield i + 1, k + 1, name, reason
                i = k
        i += 1


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    limit = int(argv[1])
    long_ones = []
    for root in argv[2:]:
        for folder, _, files in os.walk(root):
            for f in sorted(files):
                if not f.endswith(('.cpp', '.hpp', '.h', '.c')):
                    continue
                path = os.path.join(folder, f)
                with open(path, errors='replace') as fh:
                    lines = fh.read().split('\n')
                for first, last, name, reason in definitions(lines):
                    if last - first + 1 > limit:
                        long_ones.append((last - first + 1, path, first, name, reason))
    bad = 0
    for n, path, first, name, reason in sorted(long_ones, reverse=True):
        print(f"{path}:{first}: {name}: {n} lines"
              + (" (its reason is written above it)" if reason else f", over {limit}, no reason"))
        bad += 0 if reason else 1
    if bad:
        print(f"{bad} functions over {limit} lines without a `// long:` reason above them")
        return 1
    print(f"every function is at most {limit} lines or has its reason written above it")
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
