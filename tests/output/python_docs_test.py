#!/usr/bin/env python3
"""docs/python.md's examples, run as they are: two small local runs into a database and fields
files (the commands the page names), then each ```python block of the page in that directory.
A block that fails (an exception or a failed assert of its own) fails the test."""
import argparse
import os
import re
import subprocess
import sys
import tempfile

RUN = ["run", "--material", "ni-alloy-1", "--porosity", "0.4", "--d-min", "0.74", "--d-max", "0.88",
       "--particles-across", "3", "--particles-along", "2", "--fidelity", "fast", "--db", "local.db"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesoshock", required=True)
    ap.add_argument("--doc", required=True)
    args = ap.parse_args()
    args.mesoshock = os.path.abspath(args.mesoshock)
    blocks = re.findall(r"```python\n(.*?)```", open(args.doc).read(), re.S)
    if len(blocks) != 3:
        print(f"expected 3 python blocks in {args.doc}, found {len(blocks)}")
        return 1
    with tempfile.TemporaryDirectory() as d:
        for extra in (["--velocity", "0.75", "--fields", "run.h5", "--snapshots", "3"],
                      ["--velocity", "1.1", "--fields", "fast.h5"]):
            subprocess.run([args.mesoshock] + RUN + extra, cwd=d, check=True, stdout=subprocess.DEVNULL)
        failed = 0
        for k, code in enumerate(blocks):
            p = subprocess.run([sys.executable, "-c", code], cwd=d, capture_output=True, text=True)
            print(f"--- block {k + 1}: exit {p.returncode}\n{p.stdout}{p.stderr}")
            failed += p.returncode != 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
