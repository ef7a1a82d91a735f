"""Reads every Parquet artifact of a cache with pyarrow, polars and DuckDB and checks it against
docs/artifacts.md's schema table.

Usage: python interop_check.py CACHE_DIR docs/artifacts.md

For each stage directory's committed artifact (every <key>/manifest.json), every .parquet file must be documented
in the table between <!-- schema:start --> and <!-- schema:end -->, and

* pyarrow reads exactly the documented columns, in order, with the documented Arrow types (`?`
  suffix = nullable, otherwise the field is declared not null), the manifest's row count and the
  aniso.* provenance metadata;
* polars and DuckDB read the same columns with the dtype each documents for that Arrow type, and
  the same number of rows;
* no reader finds a null in a column the table documents as not nullable;
* all three readers agree on every numeric column's sum (integers exactly; floats to 1e-9 of the
  sum of absolute values, NaN = NaN) and on every string column's number of distinct values.

Every (stage, file) the table documents must have been produced. Exits non-zero with a list of
every mismatch.
"""
import json
import math
import pathlib
import re
import sys

import duckdb
import polars as pl
import pyarrow.compute as pc
import pyarrow.parquet as pq

# Arrow type (as docs/artifacts.md writes it) -> (polars dtype, DuckDB type).
READERS = {
    "bool": (pl.Boolean, "BOOLEAN"),
    "uint8": (pl.UInt8, "UTINYINT"),
    "uint16": (pl.UInt16, "USMALLINT"),
    "uint32": (pl.UInt32, "UINTEGER"),
    "uint64": (pl.UInt64, "UBIGINT"),
    "int16": (pl.Int16, "SMALLINT"),
    "int32": (pl.Int32, "INTEGER"),
    "int64": (pl.Int64, "BIGINT"),
    "double": (pl.Float64, "DOUBLE"),
    "string": (pl.String, "VARCHAR"),
}


def schema_table(doc_text: str):
    m = re.search(r"<!-- schema:start -->(.*?)<!-- schema:end -->", doc_text, re.S)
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


def axis_columns(want, path):
    """A sweep table documents its axis columns as one `<axis>` row: one column per axis of the
    sweep, named by the axis's dotted key (from the file's `aniso.config`), of type int64, double
    or string as its values are."""
    if want is None or not any(c == "<axis>" for c, _ in want):
        return want
    schema = pq.read_schema(path)
    meta = json.loads((schema.metadata or {}).get(b"aniso.config", b"{}"))
    out = []
    for c, t in want:
        if c != "<axis>":
            out.append((c, t))
            continue
        for axis in meta.get("axes", []):
            got = str(schema.field(axis["key"]).type) if axis["key"] in schema.names else "missing"
            out.append((axis["key"], got if got in ("int64", "double", "string") else f"<axis>:{got}"))
    return out


def same(a, b, scale=0.0):
    """Equal; for float sums, within 1e-9 of `scale` (the sum of absolute values, which bounds the
    rounding of any summation order), NaN = NaN."""
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, float) or isinstance(b, float):
        a, b = float(a), float(b)
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return a == b or abs(a - b) <= 1e-9 * scale
    return a == b


def check_file(path, want, name, rows, problems):
    """Checks one Parquet file with all three readers against its documented columns."""
    # pyarrow
    table = pq.read_table(path)
    got = [(f.name, str(f.type) + ("?" if f.nullable else "")) for f in table.schema]
    if got != want:
        problems.append(f"{name}: pyarrow reads columns {got} but docs/artifacts.md documents {want}")
        return None
    if table.num_rows != rows:
        problems.append(f"{name}: pyarrow reads {table.num_rows} rows, the manifest says {rows}")
    # polars
    df = pl.read_parquet(path)
    want_pl = [(c, READERS[t.rstrip("?")][0]) for c, t in want]
    got_pl = list(df.schema.items())
    if [c for c, _ in got_pl] != [c for c, _ in want_pl] or any(
        g != w for (_, g), (_, w) in zip(got_pl, want_pl)
    ):
        problems.append(f"{name}: polars reads {got_pl}, expected {want_pl}")
    if df.height != rows:
        problems.append(f"{name}: polars reads {df.height} rows, the manifest says {rows}")
    # DuckDB
    con = duckdb.connect()
    described = con.execute("DESCRIBE SELECT * FROM read_parquet(?)", [str(path)]).fetchall()
    got_db = [(r[0], r[1]) for r in described]
    want_db = [(c, READERS[t.rstrip("?")][1]) for c, t in want]
    if got_db != want_db:
        problems.append(f"{name}: DuckDB reads {got_db}, expected {want_db}")
    q = lambda c: '"' + c.replace('"', '""') + '"'
    exprs = ["count(*)"]
    for c, t in want:
        exprs.append(f"count(*) - count({q(c)})")
        base = t.rstrip("?")
        if base == "string":
            exprs.append(f"count(DISTINCT {q(c)})")
        elif base == "bool":
            exprs.append(f"sum({q(c)}::INTEGER)")
        elif base == "double":
            exprs.append(f"sum({q(c)})")
        else:
            exprs.append(f"sum({q(c)}::HUGEINT)")
    db = con.execute(f"SELECT {', '.join(exprs)} FROM read_parquet(?)", [str(path)]).fetchone()
    con.close()
    if db[0] != rows:
        problems.append(f"{name}: DuckDB reads {db[0]} rows, the manifest says {rows}")
    for i, (c, t) in enumerate(want):
        base, nullable = t.rstrip("?"), t.endswith("?")
        db_nulls, db_agg = db[1 + 2 * i], db[2 + 2 * i]
        col = table.column(c)
        nulls = {"pyarrow": col.null_count, "polars": df[c].null_count(), "DuckDB": db_nulls}
        if not nullable:
            for reader, n in nulls.items():
                if n:
                    problems.append(f"{name}: {reader} finds {n} nulls in non-nullable column {c}")
        if base == "string":
            aggs = {
                "pyarrow": len(pc.unique(col.drop_null())),
                "polars": df[c].drop_nulls().n_unique(),
                "DuckDB": db_agg,
            }
        else:
            if base == "bool":
                pa_sum = pc.sum(pc.cast(col, "int64")).as_py()
                pl_sum = df[c].cast(pl.Int64).sum()
            elif base == "double":
                pa_sum = pc.sum(col).as_py()
                pl_sum = df[c].sum()
                scale = pc.sum(pc.abs(col)).as_py() or 0.0
            else:
                pa_sum = pc.sum(pc.cast(col, "int64")).as_py()
                pl_sum = df[c].cast(pl.Int64).sum()
            if rows == 0 or col.null_count == rows:
                # An empty sum is 0 for pyarrow/polars and NULL for DuckDB: nothing to compare.
                continue
            aggs = {"pyarrow": pa_sum, "polars": pl_sum, "DuckDB": db_agg}
            if base != "double":
                aggs = {k: (int(v) if v is not None else None) for k, v in aggs.items()}
        ref = aggs["pyarrow"]
        for reader, v in aggs.items():
            if not same(v, ref, scale if base == "double" else 0.0):
                problems.append(f"{name}: column {c}: {reader} gives {v!r}, pyarrow {ref!r}")
    return table.schema


def main():
    cache, doc_text = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]).read_text()
    doc = schema_table(doc_text)
    problems, checked, produced = [], 0, set()
    # Every committed artifact: data/cache/<stage-dir>/<key>/manifest.json (variants of the config
    # share the stage directory; temporary and bookkeeping directories start with a dot).
    for stage_dir in sorted(p for p in cache.iterdir() if p.is_dir() and not p.name.startswith(".")):
      for art in sorted(p for p in stage_dir.iterdir() if p.is_dir() and not p.name.startswith(".")):
        manifest = json.loads((art / "manifest.json").read_text())
        kind = stage_dir.name.split("-")[0]
        for f in manifest["files"]:
            if not f["name"].endswith(".parquet"):
                continue
            name = f"{stage_dir.name}/{art.name[:8]}/{f['name']}"
            produced.add((kind, f["name"]))
            want = axis_columns(doc.get((kind, f["name"])), art / f["name"])
            if want is None:
                problems.append(f"{name}: not documented in docs/artifacts.md")
                continue
            unknown = [t for _, t in want if t.rstrip("?") not in READERS]
            if unknown:
                problems.append(f"{name}: docs/artifacts.md documents unknown types {unknown}")
                continue
            checked += 1
            schema = check_file(art / f["name"], want, name, f["rows"], problems)
            if schema is None:
                continue
            meta = {k.decode(): v.decode() for k, v in (schema.metadata or {}).items()}
            for k in ("aniso.stage", "aniso.key", "aniso.version", "aniso.config"):
                if k not in meta:
                    problems.append(f"{name}: metadata {k} missing")
            if meta.get("aniso.key") != manifest["key"]:
                problems.append(f"{name}: aniso.key does not match the manifest")
            json.loads(meta.get("aniso.config", "{}"))
    for stage, file in sorted(set(doc) - produced):
        problems.append(f"{stage}/{file}: documented in docs/artifacts.md but not produced by the run")
    if checked == 0:
        problems.append(f"no Parquet artifacts found under {cache}")
    if problems:
        print("\n".join(problems))
        sys.exit(1)
    print(f"{checked} Parquet files read by pyarrow, polars and DuckDB as docs/artifacts.md documents")


main()
