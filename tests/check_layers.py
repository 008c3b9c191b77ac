"""The folders of the library depend on each other one way only (docs/architecture.md):

    geometry <- spec <- model <- integrate <- reference <- control <- sim <- io <- sweep

Each header and source file under include/multilift/<folder> and src/<folder> may
include headers of its own folder and of the folders before it, never of one after it.
Exits 1 naming every include that breaks the order.

    /usr/bin/python3 tests/check_layers.py SOURCE_DIR
"""

import os
import re
import sys

ORDER = ["geometry", "spec", "model", "integrate", "reference", "control", "sim", "io", "sweep"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"multilift/([a-z_]+)/')


def main(root):
    bad = []
    seen = 0
    for base in (os.path.join(root, "include", "multilift"), os.path.join(root, "src")):
        for folder in ORDER:
            top = os.path.join(base, folder)
            for dirpath, _, files in os.walk(top):
                for name in files:
                    if not name.endswith((".hpp", ".cpp")):
                        continue
                    path = os.path.join(dirpath, name)
                    seen += 1
                    with open(path, encoding="utf-8") as fh:
                        for number, line in enumerate(fh, 1):
                            m = INCLUDE.match(line)
                            if not m:
                                continue
                            target = m.group(1)
                            if target not in ORDER:
                                bad.append(f"{path}:{number}: includes unknown folder {target}")
                            elif ORDER.index(target) > ORDER.index(folder):
                                bad.append(f"{path}:{number}: {folder} includes {target}, "
                                           f"a later layer")
    if seen < 20:
        bad.append(f"only {seen} files found under {root}: wrong source folder?")
    for b in bad:
        print(b)
    print(f"{seen} files checked, {len(bad)} include(s) against the layer order")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
