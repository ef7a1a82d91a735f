#!/usr/bin/env python3
"""Recomputes the `expected` values of tests/vectors/stats/cases.json from each case's inputs with
scipy / statsmodels / numpy (stats_reference.py) and compares them with the committed values: per
case, identical (every number equal as f64) or the largest relative error by the README's rule.
`--write` replaces the expected values in the file instead, in the file's own layout.

    $(tools/venv.sh stats) tools/crosscheck/regen_stats_expected.py [--write] [CASES.json]
"""
import argparse
import json
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import stats_reference  # noqa: E402

DEFAULT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "stats" / "cases.json"


def flat(v):
    if isinstance(v, list):
        for x in v:
            yield from flat(x)
    else:
        yield v


def rel_err(a, e, floor):
    if a is None or e is None:
        return 0.0 if a is e else math.inf
    if a == e:
        return 0.0
    return abs(a - e) / max(abs(e), floor)


def max_err(new, old):
    """The comparison rule of tests/vectors/stats/README.md (floor 1e-300 for scalars,
    1e-14 max|e| inside arrays)."""
    worst = 0.0
    for key, e in old.items():
        a = new.get(key)
        if isinstance(e, list):
            ef, af = list(flat(e)), list(flat(a if isinstance(a, list) else [a]))
            if len(ef) != len(af):
                return math.inf
            floor = 1e-14 * max((abs(x) for x in ef if x is not None), default=0.0)
            worst = max([worst] + [rel_err(x, y, floor) for x, y in zip(af, ef)])
        else:
            worst = max(worst, rel_err(a, e, 1e-300))
    return worst


def dump(v, ind=0):
    """cases.json's layout: one-space indent, arrays of numbers on one line."""
    pad = " " * ind
    if isinstance(v, dict):
        items = [f"{pad} {json.dumps(k)}: {dump(x, ind + 1)}" for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(v, list):
        if all(not isinstance(x, (list, dict)) for x in v):
            return "[" + ", ".join(json.dumps(x) for x in v) + "]"
        return "[\n" + ",\n".join(pad + " " + dump(x, ind + 1) for x in v) + "\n" + pad + "]"
    return json.dumps(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="overwrite the expected values")
    ap.add_argument("cases", nargs="?", default=str(DEFAULT))
    a = ap.parse_args()
    path = pathlib.Path(a.cases)
    doc = json.loads(path.read_text())
    identical, failed = 0, 0
    for case in doc["cases"]:
        new = stats_reference.evaluate(case["kind"], case.get("params"), case["inputs"])
        if a.write:
            case["expected"] = new
            continue
        err = max_err(new, case["expected"])
        tol = case.get("tol", doc["meta"].get("default_rel_tol", 1e-10))
        if err == 0.0:
            identical += 1
        else:
            ok = err <= tol
            failed += not ok
            print(f"{case['id']}: max relative error {err:.3g} ({'within' if ok else 'ABOVE'} tol {tol:g})")
    if a.write:
        path.write_text(dump(doc) + "\n")
        print(f"wrote {path} ({stats_reference.versions()})")
        return
    n = len(doc["cases"])
    print(f"{identical} of {n} cases identical, {n - identical - failed} within their tolerance, {failed} above "
          f"({stats_reference.versions()})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
