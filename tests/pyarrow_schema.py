"""Reads every Parquet artifact of a cache with pyarrow and checks it against docs/artifacts.md's schema table.

Usage: python pyarrow_schema.py CACHE_DIR docs/artifacts.md

For each stage directory's current artifact (latest.json), every .parquet file must be documented
in the table between <!-- schema:start --> and <!-- schema:end -->, with exactly the documented
columns, in order, with the documented Arrow types (`?` suffix = nullable, otherwise not null),
and must carry the aniso.* provenance metadata. Exits non-zero with a list of every mismatch.
"""
import json
import pathlib
import re
import sys

import pyarrow.parquet as pq


def schema_table(readme: str):
    m = re.search(r"<!-- schema:start -->(.*?)<!-- schema:end -->", readme, re.S)
    if not m:
        sys.exit("docs/artifacts.md has no schema table between <!-- schema:start --> and <!-- schema:end -->")
    doc = {}
    for line in m.group(1).splitlines():
        cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
        if len(cells) < 5 or cells[0] in ("stage", "") or set(cells[0]) <= {"-", ":"}:
            continue
        stage, file, column, typ = cells[:4]
        doc.setdefault((stage, file), []).append((column, typ))
    return doc


def main():
    cache, readme = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]).read_text()
    doc = schema_table(readme)
    problems, checked = [], 0
    for stage_dir in sorted(p for p in cache.iterdir() if p.is_dir()):
        latest = stage_dir / "latest.json"
        if not latest.exists():
            continue
        manifest = json.loads(latest.read_text())
        kind = stage_dir.name.split("-")[0]
        art = stage_dir / manifest["key"]
        for f in manifest["files"]:
            if not f["name"].endswith(".parquet"):
                continue
            table = pq.read_table(art / f["name"])
            checked += 1
            want = doc.get((kind, f["name"]))
            if want is None:
                problems.append(f"{kind}/{f['name']}: not documented in docs/artifacts.md")
                continue
            got = [(fld.name, str(fld.type) + ("?" if fld.nullable else "")) for fld in table.schema]
            if got != want:
                problems.append(f"{kind}/{f['name']}: columns {got} but docs/artifacts.md documents {want}")
            if table.num_rows != f["rows"]:
                problems.append(f"{kind}/{f['name']}: {table.num_rows} rows, manifest says {f['rows']}")
            meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
            for k in ("aniso.stage", "aniso.key", "aniso.version", "aniso.config"):
                if k not in meta:
                    problems.append(f"{kind}/{f['name']}: metadata {k} missing")
            if meta.get("aniso.key") != manifest["key"]:
                problems.append(f"{kind}/{f['name']}: aniso.key does not match the manifest")
            json.loads(meta.get("aniso.config", "{}"))
    if checked == 0:
        problems.append(f"no Parquet artifacts found under {cache}")
    if problems:
        print("\n".join(problems))
        sys.exit(1)
    print(f"{checked} Parquet files match docs/artifacts.md")


main()
