#!/usr/bin/env python3
"""Regenerate (or check) the command output README.md quotes, so it cannot go stale.

A quoted example is a block of README.md between

    <!-- example: stormlife ARGS... -->
    ```text
    ...the command's output...
    ```
    <!-- /example -->

`--write` runs each command (the `stormlife` binary: $STORMLIFE_BIN, else target/release, else
`cargo run --release --quiet --`) from the repository root and puts its stdout in the block;
`--check` runs them and fails when a block differs from the output (wall times masked: `in
5.21 s` and `5.2 s` compare equal whatever the digits). A `--out DIR` of a command is replaced
by a fresh temporary folder (the output shows the README's name for it). Examples marked `<!-- example recorded DATE on MACHINE: ... -->`
are expensive (the 1,000-realisation default study): neither mode runs them unless `--all`.

    python3 scripts/readme_examples.py --check     # CI (.ci/run)
    python3 scripts/readme_examples.py --write     # after a change that moves the output
"""
import argparse
import os
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
BLOCK = re.compile(
    r"(?P<open><!-- example(?P<recorded> recorded [^:]*)?: (?P<cmd>.+?) -->\n```text\n)"
    r"(?P<body>.*?)"
    r"(?P<close>```\n<!-- /example -->)",
    re.S,
)
TIME = re.compile(r"\b\d+(?:\.\d+)? (?:s|ms)\b")


def binary():
    if os.environ.get("STORMLIFE_BIN"):
        return [os.environ["STORMLIFE_BIN"]]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    built = target / "release" / "stormlife"
    if built.exists():
        return [str(built)]
    return ["cargo", "run", "--release", "--quiet", "--"]


def run(cmd):
    args = shlex.split(cmd)
    if args[0] != "stormlife":
        sys.exit(f"readme_examples: an example must start with `stormlife`: {cmd}")
    shown = None
    with tempfile.TemporaryDirectory() as tmp:
        if "--out" in args:
            i = args.index("--out") + 1
            shown, args[i] = args[i], str(Path(tmp) / Path(args[i]).name)
            temporary = args[i]
        done = subprocess.run(
            binary() + args[1:], cwd=ROOT, capture_output=True, text=True
        )
    if done.returncode != 0:
        sys.exit(f"readme_examples: `{cmd}` failed ({done.returncode}):\n{done.stderr}")
    # The output names the temporary folder: show the command's own `--out`.
    return done.stdout.replace(temporary, shown) if shown else done.stdout


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="rewrite the blocks")
    mode.add_argument("--check", action="store_true", help="fail if a block is stale")
    parser.add_argument("--all", action="store_true", help="the recorded examples too")
    opts = parser.parse_args()
    text = README.read_text()
    stale = []

    def replace(m):
        if m.group("recorded") and not opts.all:
            return m.group(0)
        cmd = m.group("cmd")
        print(f"readme_examples: {cmd}", file=sys.stderr)
        out = run(cmd)
        if TIME.sub("T s", out) != TIME.sub("T s", m.group("body")):
            stale.append(cmd)
        return m.group("open") + out + m.group("close")

    new = BLOCK.sub(replace, text)
    if not BLOCK.search(text):
        sys.exit("readme_examples: README.md has no example blocks")
    if opts.write:
        if new != text:
            tmp = README.with_suffix(".md.tmp")
            tmp.write_text(new)
            tmp.replace(README)
        print(f"readme_examples: {len(stale)} block(s) rewritten", file=sys.stderr)
    elif stale:
        sys.exit(
            "readme_examples: README.md quotes stale output of:\n  "
            + "\n  ".join(stale)
            + "\nregenerate: python3 scripts/readme_examples.py --write"
        )
    else:
        print("readme_examples: every quoted example is current", file=sys.stderr)


if __name__ == "__main__":
    main()
