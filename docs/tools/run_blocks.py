"""Runs every code block the documentation marks as runnable (a fence "```sh run" or "```python
run") in README.md and docs/**/*.md, from the repository root, in order, the blocks of one file
sharing a fresh temporary directory as TMPDIR (a tutorial's steps build on each other), with
build/ on PATH and build/python importable.
Prints each block's file and line; exits 1 at the first that fails, with its output.
    /usr/bin/python3 docs/tools/run_blocks.py [--list]"""
import glob
import os
import re
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FENCE = re.compile(r"^```(sh|bash|python) run\s*$")


def blocks():
    for path in ["README.md"] + sorted(glob.glob("docs/**/*.md", recursive=True)):
        lines = open(os.path.join(root, path), encoding="utf-8").read().split("\n")
        i = 0
        while i < len(lines):
            m = FENCE.match(lines[i])
            if m:
                start, body = i + 1, []
                i += 1
                while i < len(lines) and not lines[i].startswith("```"):
                    body.append(lines[i])
                    i += 1
                yield path, start, m.group(1), "\n".join(body) + "\n"
            i += 1


def main():
    found = list(blocks())
    if "--list" in sys.argv:
        for path, line, kind, _ in found:
            print(f"{path}:{line} {kind}")
        return 0
    env = dict(os.environ)
    env["PATH"] = os.path.join(root, "build") + os.pathsep + env.get("PATH", "")
    env["PYTHONPATH"] = os.path.join(root, "build", "python") + os.pathsep + env.get("PYTHONPATH", "")
    for file in dict.fromkeys(path for path, _, _, _ in found):
        with tempfile.TemporaryDirectory(prefix="flotilla_doc_blocks_") as tmp:
            env["TMPDIR"] = tmp
            for path, line, kind, code in (b for b in found if b[0] == file):
                if kind == "python":
                    command = ["/usr/bin/python3", "-c", code]
                else:
                    command = ["bash", "-euo", "pipefail", "-c", code]
                r = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True, timeout=300)
                if r.returncode != 0:
                    print(f"FAIL {path}:{line} ({kind}), exit {r.returncode}:\n{r.stdout}{r.stderr}")
                    return 1
                print(f"ran {path}:{line} ({kind})")
    if not found:
        print("no runnable block found")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
