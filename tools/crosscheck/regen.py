"""What the regen_*_vectors.py scripts share: reading a vector CSV, and comparing (or overwriting)
a folder's committed outputs with freshly computed ones."""
import argparse
import csv
import pathlib
import sys

import numpy as np


def columns(path, dtype):
    """A CSV file as {column: numpy array of dtype}."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([dtype(r[k]) for r in rows], dtype=dtype) for k in (rows[0].keys() if rows else [])}


def main(doc, default_folders, outputs):
    """Command line of a regen script: `outputs(folder)` gives {file name: text}; every file is
    compared byte for byte with the committed one (exit 1 if any differs), or written with --write."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="overwrite the committed files")
    ap.add_argument("folders", nargs="*", help="default: " + ", ".join(str(f) for f in default_folders))
    a = ap.parse_args()
    differ = 0
    for folder in [pathlib.Path(f) for f in a.folders] or default_folders:
        for name, text in outputs(folder).items():
            path = folder / name
            if a.write:
                path.write_text(text)
                print(f"wrote {path}")
            elif path.read_text() == text:
                print(f"{path}: identical")
            else:
                differ += 1
                print(f"{path}: DIFFERS")
    sys.exit(1 if differ else 0)
