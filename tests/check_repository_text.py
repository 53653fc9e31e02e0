#!/usr/bin/env python3
"""Checks on the repository's text, independent of any build.

  check_repository_text.py ROOT machine-paths
      fails when a tracked text file holds an absolute path of one machine: a path starting
      with one of the top-level folders work, tmp, root or home followed by a name (system paths
      such as /usr/share or /dev/null are allowed).
  check_repository_text.py ROOT history-word
      fails when README.md or a file under docs/, bench/, dem/, structure/, coupling/, apps/,
      tests/ or scripts/ holds the development-diary word HISTORY_WORD matches (any case, whole
      word): the manual and the code describe the software, not how it was developed (a resumed
      run is a "leg" or a "run").

The files are those `git ls-files` lists in ROOT; without git (or outside a git work tree) every
file under ROOT except .git/ and build folders. Binary files (a NUL byte in the first 8 KiB) are
skipped. Each finding is printed as path:line: text; the exit status is 1 when there is one.
"""
import os
import re
import subprocess
import sys

# "/" + one of the folders + "/" + a letter, not preceded by a name character (so that a
# relative path such as build/tmp/x does not count)
MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|tmp|root|home)/[A-Za-z_]")
HISTORY_WORD = re.compile(r"\bsess" + r"ions?\b", re.IGNORECASE)  # split: not a match itself
HISTORY_DIRS = ("docs", "bench", "dem", "structure", "coupling", "apps", "tests", "scripts")
SKIP_DIRS = {".git", "__pycache__"}  # anywhere; at the top also build*/ and results/ (outputs)


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True,
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout
        files = [f for f in out.decode("utf-8", "surrogateescape").split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for d, dirs, names in os.walk(root):
        top = os.path.samefile(d, root)
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not (
            top and (x.startswith("build") or x == "results")))
        for n in sorted(names):
            files.append(os.path.relpath(os.path.join(d, n), root))
    return files


def text_lines(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None  # a tracked file deleted in the work tree, a broken link
    if b"\0" in data[:8192]:
        return None
    return data.decode("utf-8", "replace").splitlines()


def main(argv):
    if len(argv) != 3 or argv[2] not in ("machine-paths", "history-word"):
        sys.exit("usage: check_repository_text.py ROOT machine-paths|history-word")
    root, check = argv[1], argv[2]
    if check == "machine-paths":
        pattern = MACHINE_PATH
        files = tracked_files(root)
    else:
        pattern = HISTORY_WORD
        files = [f for f in tracked_files(root)
                 if f == "README.md" or f.replace(os.sep, "/").split("/")[0] in HISTORY_DIRS]
    found = 0
    for rel in files:
        lines = text_lines(os.path.join(root, rel))
        if lines is None:
            continue
        for i, line in enumerate(lines, 1):
            if pattern.search(line):
                found += 1
                print(f"{rel}:{i}: {line.strip()[:200]}")
    what = ("absolute machine path(s)" if check == "machine-paths"
            else "use(s) of the development-diary word")
    if found:
        print(f"{found} {what} found ({len(files)} files checked)")
        return 1
    print(f"no {what} ({len(files)} files checked)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
