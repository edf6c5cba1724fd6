#!/usr/bin/env python3
"""Check that pyarrow, polars and DuckDB read a `tcvt sweep` output folder.

Usage:  python tests/interop/read_back.py DIR

DIR is the -o folder of a finished, unsharded sweep (designs.parquet assembled), or the OUT
of a `tcvt collect` of its shards. Checks
row counts against DIR/sweep.json, column dtypes, the per-column `unit` field metadata,
the file-level `units` JSON, the file metadata (sweep text, tcvt version, backend,
adapter), the row counts of the _SUCCESS manifest, and that all three readers agree. Exits non-zero on the first failure.
"""
import json
import sys
from pathlib import Path

import duckdb
import polars as pl
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

# A few columns per table and the Arrow type they must have.
DESIGN_TYPES = {
    "design_id": pa.string(),
    "cavity_id": pa.string(),
    "design_index": pa.uint64(),
    "geometry_cavity_radius": pa.float64(),
    "cam_preload": pa.float64(),
    "rollers_per_cavity": pa.uint32(),
    "placement": pa.string(),
    "motor_max_speed": pa.float64(),
    "status": pa.string(),
    "efficiency_best": pa.float64(),
    "p0_max": pa.float64(),
}
MAP_TYPES = {
    "design_id": pa.string(),
    "theta": pa.float64(),
    "input_torque": pa.float64(),
    "status": pa.string(),
    "efficiency": pa.float64(),
    "p0_in": pa.float64(),
    "evaluations": pa.uint32(),
}
UNITS = {
    "geometry_cavity_radius": "m",
    "geometry_half_cone_angle_deg": "deg",
    "motor_power": "W",
    "motor_max_speed": "rad/s",
    "p0_max": "Pa",
    "film_min": "m",
    "theta": "rad",
    "input_torque": "N·m",
    "input_speed": "rad/s",
    "loss_spin": "W",
    "efficiency": "-",
}


def fail(msg):
    print(f"read_back: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def check_schema(schema, types, what):
    for name, t in types.items():
        check(name in schema.names, f"{what}: column {name} missing")
        check(schema.field(name).type == t, f"{what}: {name} is {schema.field(name).type}, want {t}")
    for f in schema:
        md = f.metadata or {}
        check(b"unit" in md, f"{what}: column {f.name} has no unit metadata")
        if f.name in UNITS:
            got = md[b"unit"].decode()
            check(got == UNITS[f.name], f"{what}: {f.name} unit {got!r}, want {UNITS[f.name]!r}")


def check_file_metadata(path):
    md = pq.read_metadata(path).metadata
    for key in (b"units", b"sweep_text", b"tcvt_version", b"backend", b"adapter"):
        check(key in md, f"{path}: file metadata lacks {key.decode()}")
    units = json.loads(md[b"units"])
    check(all(isinstance(v, str) for v in units.values()), f"{path}: units is not column -> unit")
    return units


def main():
    if len(sys.argv) != 2:
        fail("usage: read_back.py DIR")
    out = Path(sys.argv[1])
    manifest = json.loads((out / "sweep.json").read_text())
    n_designs = manifest["designs"]
    n_points = manifest["points_per_design"]
    designs_path = out / "designs.parquet"
    maps_glob = str(out / "maps" / "*" / "*.parquet")

    # pyarrow
    designs = pq.read_table(designs_path)
    check(designs.num_rows == n_designs, f"pyarrow: designs has {designs.num_rows} rows, want {n_designs}")
    check_schema(designs.schema, DESIGN_TYPES, "pyarrow designs")
    units = check_file_metadata(designs_path)
    check(units["geometry_cavity_radius"] == "m", "designs units JSON")
    maps_ds = ds.dataset(out / "maps", format="parquet", partitioning="hive")
    maps = maps_ds.to_table()
    check(maps.num_rows == n_designs * n_points, f"pyarrow: maps has {maps.num_rows} rows, want {n_designs * n_points}")
    check("chunk" in maps.schema.names, "pyarrow: hive partition column `chunk` missing")
    first_map = next(iter(sorted((out / "maps").glob("*/*.parquet"))))
    check_schema(pq.read_schema(first_map), MAP_TYPES, "pyarrow maps")
    check(check_file_metadata(first_map)["theta"] == "rad", "maps units JSON")
    ok_pa = pa.compute.sum(pa.compute.equal(maps["status"], "ok")).as_py() or 0

    # polars
    pd_designs = pl.read_parquet(designs_path)
    check(pd_designs.height == n_designs, f"polars: designs has {pd_designs.height} rows")
    check(pd_designs.schema["design_index"] == pl.UInt64, f"polars: design_index is {pd_designs.schema['design_index']}")
    check(pd_designs.schema["rollers_per_cavity"] == pl.UInt32, "polars: rollers_per_cavity dtype")
    check(pd_designs.schema["efficiency_best"] == pl.Float64, "polars: efficiency_best dtype")
    pl_maps = pl.scan_parquet(maps_glob, hive_partitioning=True).collect()
    check(pl_maps.height == n_designs * n_points, f"polars: maps has {pl_maps.height} rows")
    check(pl_maps.schema["status"] in (pl.String, pl.Utf8), "polars: status dtype")
    ok_pl = pl_maps.filter(pl.col("status") == "ok").height
    check(ok_pl == ok_pa, f"polars ok rows {ok_pl} != pyarrow {ok_pa}")
    joined = pl_maps.join(pd_designs.select("design_id", "placement"), on="design_id", how="left")
    check(joined["placement"].null_count() == 0, "polars: every map row joins a design")

    # DuckDB
    con = duckdb.connect()
    n = con.execute(f"select count(*) from read_parquet('{designs_path}')").fetchone()[0]
    check(n == n_designs, f"duckdb: designs has {n} rows")
    n = con.execute(f"select count(*) from read_parquet('{maps_glob}', hive_partitioning = true)").fetchone()[0]
    check(n == n_designs * n_points, f"duckdb: maps has {n} rows")
    ok_db = con.execute(
        f"select count(*) from read_parquet('{maps_glob}', hive_partitioning = true) where status = 'ok'"
    ).fetchone()[0]
    check(ok_db == ok_pa, f"duckdb ok rows {ok_db} != pyarrow {ok_pa}")
    types = dict(con.execute(f"select column_name, column_type from (describe select * from read_parquet('{designs_path}'))").fetchall())
    check(types["design_index"] == "UBIGINT", f"duckdb: design_index is {types['design_index']}")
    check(types["geometry_cavity_radius"] == "DOUBLE", "duckdb: geometry_cavity_radius type")
    kv = dict(
        (k.decode() if isinstance(k, bytes) else k, v.decode() if isinstance(v, bytes) else v)
        for k, v in con.execute(f"select key, value from parquet_kv_metadata('{designs_path}')").fetchall()
    )
    check(json.loads(kv["units"])["p0_max"] == "Pa", "duckdb: units metadata")
    check(kv["backend"] in ("cpu", "gpu"), f"duckdb: backend {kv['backend']!r}")

    # Launches (when the sweep ran any): rows = Σ steps of the designs' launch columns; the
    # summary columns are nullable float64 with units; one launch name per requested launch.
    if (out / "launches").is_dir():
        launches = ds.dataset(out / "launches", format="parquet", partitioning="hive").to_table()
        want = 0
        for name in ("paper_25s", "full_load_100kmh"):
            want += pa.compute.sum(designs[f"{name}_steps"]).as_py() or 0
            check(designs.schema.field(f"{name}_motor_energy_j").type == pa.float64(), f"{name}_motor_energy_j type")
            check(units[f"{name}_motor_energy_j"] == "J", f"{name}_motor_energy_j unit")
        check(launches.num_rows == want, f"pyarrow: launches has {launches.num_rows} rows, want {want}")
        first_launch = next(iter(sorted((out / "launches").glob("*/*.parquet"))))
        lunits = check_file_metadata(first_launch)
        check(lunits["speed"] == "m/s" and lunits["motor_power"] == "W", "launches units JSON")
        n = con.execute(
            f"select count(*) from read_parquet('{out / 'launches' / '*' / '*.parquet'}', hive_partitioning = true)"
        ).fetchone()[0]
        check(n == want, f"duckdb: launches has {n} rows, want {want}")
        pl_l = pl.scan_parquet(str(out / "launches" / "*" / "*.parquet"), hive_partitioning=True).collect()
        check(pl_l.height == want, f"polars: launches has {pl_l.height} rows, want {want}")

    # The success manifest (a finished run, or a `tcvt collect` of shards) counts the same rows.
    success = out / "_SUCCESS"
    check(success.is_file(), "no _SUCCESS manifest")
    done = json.loads(success.read_text())
    check(done["shard"] == "1/1", f"_SUCCESS shard {done['shard']}")
    check(done["layout_hash"] == manifest["layout_hash"], "_SUCCESS layout hash differs from sweep.json")
    check(done["rows"]["designs"] == n_designs, f"_SUCCESS designs {done['rows']['designs']}")
    check(done["rows"]["maps"] == n_designs * n_points, f"_SUCCESS maps {done['rows']['maps']}")
    if (out / "launches").is_dir():
        check(done["rows"]["launches"] == want, f"_SUCCESS launches {done['rows']['launches']}, want {want}")

    print(
        f"read_back: ok: pyarrow {pa.__version__}, polars {pl.__version__}, duckdb {duckdb.__version__}: "
        f"{n_designs} designs, {n_designs * n_points} map rows ({ok_pa} ok), units and metadata present"
    )


if __name__ == "__main__":
    main()
