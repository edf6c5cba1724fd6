#!/usr/bin/env python3
"""Compare the Parquet files of two `tcvt sweep` output folders, exactly.

    compare_sweeps.py DIR_A DIR_B [--ignore-key KEY]... [--ignore-field-key KEY]...
                                  [--unit-change OLD NEW]... [--ignore-units] [--sweep-json]

Every `*.parquet` under DIR_A and DIR_B (matched by relative path) is compared for:
  - the Arrow schema: column names and order, types, nullability;
  - each field's metadata (`unit`, `description`, ...);
  - the file's key-value metadata (`units` JSON, `sweep_text`, `backend`, ...), with the
    `ARROW:schema` key left out (it re-encodes the schema compared above);
  - the layout: row groups and their row counts, each column chunk's compression;
  - every value: nulls where nulls are, floats by their bits (so NaN payloads and -0.0
    count), everything else by equality.
With --sweep-json, `sweep.json` (the layout, not a table) is compared as JSON too.

--unit-change OLD NEW accepts a unit spelled OLD in DIR_A and NEW in DIR_B (field metadata
and the `units` key), reports how many columns it covered, and does not fail on it.
Exit status: 0 when nothing but accepted changes differ, 1 on any other difference, 2 on
bad arguments or unreadable folders. Needs pyarrow (no numpy).
"""

import argparse
import json
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

SCHEMA_KEY = "ARROW:schema"
MAX_EXAMPLES = 5


class Report:
    def __init__(self):
        self.diffs = []  # (file, message)
        self.accepted = {}  # (old, new) -> [file:column, ...]

    def diff(self, file, msg):
        self.diffs.append((file, msg))

    def accept(self, old, new, where):
        self.accepted.setdefault((old, new), []).append(where)


def parquet_files(root):
    return {p.relative_to(root).as_posix(): p for p in sorted(root.rglob("*.parquet"))}


def compare_units(rel, where, a, b, args, rep):
    """Compare one column's unit; record an accepted change, or a difference."""
    if a == b or args.ignore_units:
        return
    if (a, b) in args.unit_changes:
        rep.accept(a, b, f"{rel}:{where}")
    else:
        rep.diff(rel, f"{where}: unit {a!r} != {b!r}")


def decode(md):
    return {k.decode(): v.decode() for k, v in (md or {}).items()}


def compare_schema(rel, sa, sb, args, rep):
    names_a, names_b = sa.names, sb.names
    if names_a != names_b:
        only_a = [n for n in names_a if n not in names_b]
        only_b = [n for n in names_b if n not in names_a]
        rep.diff(rel, f"columns differ: only in A {only_a}, only in B {only_b}"
                 + ("" if only_a or only_b else " (same names, other order)"))
    for name in names_a:
        if name not in names_b:
            continue
        fa, fb = sa.field(name), sb.field(name)
        if fa.type != fb.type:
            rep.diff(rel, f"{name}: type {fa.type} != {fb.type}")
        if fa.nullable != fb.nullable:
            rep.diff(rel, f"{name}: nullable {fa.nullable} != {fb.nullable}")
        ma, mb = decode(fa.metadata), decode(fb.metadata)
        for key in sorted(set(ma) | set(mb)):
            if key in args.ignore_field_keys:
                continue
            va, vb = ma.get(key), mb.get(key)
            if key == "unit" and va is not None and vb is not None:
                compare_units(rel, f"{name} (field metadata)", va, vb, args, rep)
            elif va != vb:
                rep.diff(rel, f"{name}: field metadata {key!r}: {va!r} != {vb!r}")


def compare_kv(rel, ka, kb, args, rep):
    for key in sorted(set(ka) | set(kb)):
        if key == SCHEMA_KEY or key in args.ignore_keys:
            continue
        va, vb = ka.get(key), kb.get(key)
        if va is None or vb is None:
            rep.diff(rel, f"key-value metadata {key!r} only in {'B' if va is None else 'A'}")
        elif key == "units":
            ua, ub = json.loads(va), json.loads(vb)
            if list(ua) != list(ub):
                rep.diff(rel, f"`units` lists other columns: {list(ua)} != {list(ub)}")
            for col in ua:
                if col in ub:
                    compare_units(rel, f"{col} (`units` key)", ua[col], ub[col], args, rep)
        elif va != vb:
            rep.diff(rel, f"key-value metadata {key!r} differs:\n    A: {va[:200]!r}\n    B: {vb[:200]!r}")


def float_bits(arr):
    """The array's values reinterpreted as unsigned integers of the same width."""
    width = {pa.float64(): pa.uint64(), pa.float32(): pa.uint32(), pa.float16(): pa.uint16()}[arr.type]
    return pa.Array.from_buffers(width, len(arr), [None, arr.buffers()[1]], offset=arr.offset)


def compare_values(rel, name, ca, cb, rep):
    a, b = ca.combine_chunks(), cb.combine_chunks()
    if len(a) != len(b):
        rep.diff(rel, f"{name}: {len(a)} rows != {len(b)}")
        return
    na, nb = a.is_null(), b.is_null()
    bad = pc.not_equal(na, nb)
    if pa.types.is_floating(a.type) and a.type == b.type:
        xa, xb = float_bits(a), float_bits(b)
    else:
        xa, xb = a, b
    valid = pc.and_(pc.invert(na), pc.invert(nb))
    neq = pc.fill_null(pc.not_equal(xa, xb), True)
    bad = pc.or_(bad, pc.and_(valid, neq))
    count = pc.sum(bad).as_py() or 0
    if count:
        rows = [i for i, v in enumerate(bad.to_pylist()) if v][:MAX_EXAMPLES]
        ex = ", ".join(f"row {i}: {a[i].as_py()!r} != {b[i].as_py()!r}" for i in rows)
        rep.diff(rel, f"{name}: {count} of {len(a)} values differ ({ex})")


def compare_file(rel, pa_path, pb_path, args, rep):
    fa, fb = pq.ParquetFile(pa_path), pq.ParquetFile(pb_path)
    sa, sb = fa.schema_arrow, fb.schema_arrow
    compare_schema(rel, sa, sb, args, rep)
    compare_kv(rel, decode(fa.metadata.metadata), decode(fb.metadata.metadata), args, rep)
    ma, mb = fa.metadata, fb.metadata
    ga = [ma.row_group(i).num_rows for i in range(ma.num_row_groups)]
    gb = [mb.row_group(i).num_rows for i in range(mb.num_row_groups)]
    if ga != gb:
        rep.diff(rel, f"row groups (rows each) {ga} != {gb}")
    else:
        for g in range(ma.num_row_groups):
            for c in range(min(ma.num_columns, mb.num_columns)):
                za = ma.row_group(g).column(c).compression
                zb = mb.row_group(g).column(c).compression
                if za != zb:
                    rep.diff(rel, f"row group {g} column {c}: compression {za} != {zb}")
    ta, tb = fa.read(), fb.read()
    for name in sa.names:
        if name in sb.names and sa.field(name).type == sb.field(name).type:
            compare_values(rel, name, ta.column(name), tb.column(name), rep)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir_a", type=Path)
    ap.add_argument("dir_b", type=Path)
    ap.add_argument("--ignore-key", dest="ignore_keys", action="append", default=[], metavar="KEY",
                    help="file key-value metadata key to skip (repeatable), e.g. adapter")
    ap.add_argument("--ignore-field-key", dest="ignore_field_keys", action="append", default=[],
                    metavar="KEY", help="field metadata key to skip (repeatable), e.g. description")
    ap.add_argument("--unit-change", dest="unit_changes", action="append", nargs=2, default=[],
                    metavar=("OLD", "NEW"), help="accept unit OLD in DIR_A spelled NEW in DIR_B (repeatable)")
    ap.add_argument("--ignore-units", action="store_true", help="do not compare units at all")
    ap.add_argument("--sweep-json", action="store_true", help="also compare sweep.json (as JSON)")
    args = ap.parse_args()
    args.unit_changes = {tuple(p) for p in args.unit_changes}
    for d in (args.dir_a, args.dir_b):
        if not d.is_dir():
            print(f"{d}: not a folder", file=sys.stderr)
            return 2

    rep = Report()
    fa, fb = parquet_files(args.dir_a), parquet_files(args.dir_b)
    if not fa and not fb:
        print("no Parquet files in either folder", file=sys.stderr)
        return 2
    for rel in sorted(set(fa) ^ set(fb)):
        rep.diff(rel, f"only in {'A' if rel in fa else 'B'}")
    common = sorted(set(fa) & set(fb))
    for rel in common:
        compare_file(rel, fa[rel], fb[rel], args, rep)
    if args.sweep_json:
        ja, jb = args.dir_a / "sweep.json", args.dir_b / "sweep.json"
        if not (ja.is_file() and jb.is_file()):
            rep.diff("sweep.json", "missing in " + " and ".join(d for d, j in (("A", ja), ("B", jb)) if not j.is_file()))
        else:
            va, vb = json.loads(ja.read_text()), json.loads(jb.read_text())
            for key in sorted(set(va) | set(vb)):
                if va.get(key) != vb.get(key):
                    rep.diff("sweep.json", f"{key!r}: {va.get(key)!r} != {vb.get(key)!r}")

    print(f"A: {args.dir_a}\nB: {args.dir_b}")
    differing = {f for f, _ in rep.diffs}
    for rel in common:
        rows = pq.ParquetFile(fa[rel]).metadata.num_rows
        print(f"  {'DIFFERS' if rel in differing else 'same   '}  {rel} ({rows} rows)")
    for (old, new), where in sorted(rep.accepted.items()):
        cols = sorted({w.split(":", 1)[1].split(" (")[0] for w in where})
        files = sorted({w.split(":", 1)[0] for w in where})
        print(f"accepted unit change {old!r} -> {new!r}: {len(cols)} columns in {len(files)} files: "
              + ", ".join(cols))
    for f, msg in rep.diffs:
        print(f"DIFF {f}: {msg}")
    print(f"{len(rep.diffs)} differences in {len(differing)} files, {len(common)} files compared")
    return 1 if rep.diffs else 0


if __name__ == "__main__":
    sys.exit(main())
