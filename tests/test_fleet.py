"""`batch` on a real Dask cluster: a `dask scheduler` and two `dask worker` processes on loopback.

The batch: golden captures, copies with site and cell metadata (one of them of a mapped cell: the kinematic
rules), a rotated set, a damaged file and a file that is not MCAP at all. Its findings, read back with pandas
and with DuckDB, must equal `check --format json` of each capture; a second batch checks nothing; one new
capture is the only one checked; a capture whose verdict changed is on the fleet page.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
from typer.testing import CliRunner

from analyzer.capture import (
    CaptureWriter,
    ConnectionEvent,
    GapRecord,
    LineRecord,
    read_metadata,
    read_records,
)
from analyzer.cell import demo_cell_path
from analyzer.cli import app
from analyzer.fleet.store import finding_json
from tests.processes import ENV, free_port

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "captures" / "golden"
BIN = Path(sys.executable).parent
DAY = 86_400 * 10**9


def _shifted(record: Any, dt: int) -> Any:
    if isinstance(record, LineRecord):
        return LineRecord(record.connection, record.direction, record.time_ns + dt, record.line)
    if isinstance(record, ConnectionEvent):
        return ConnectionEvent(record.connection, record.time_ns + dt, record.kind, record.client, record.upstream,
                               record.closed_by, record.reason)
    assert isinstance(record, GapRecord)
    return GapRecord(record.connection, record.direction, record.time_ns + dt, record.lines_lost,
                     record.bytes_lost, record.reason)


def copy_capture(src: Path, dst: Path, days_ago: int | None = None, rotate_bytes: int | None = None,
                 chunk_size: int = 1024 * 1024, **meta: str) -> list[Path]:
    """A golden capture rewritten by the real CaptureWriter with other metadata (and times moved to recent days)."""
    old = read_metadata([src])[0]
    recs = list(read_records([src]))
    dt = 0
    if days_ago is not None:
        target = int((datetime.now(UTC) - timedelta(days=days_ago)).timestamp() * 1e9)
        dt = target - recs[0].time_ns
    w = CaptureWriter(dst, {"listen": old["listen"], "upstream": old["upstream"], **meta},
                      rotate_bytes=rotate_bytes, flush_interval=0.01, chunk_size=chunk_size,
                      overwrite=True)  # a site uploading a new capture under the same name
    for i, r in enumerate(recs):
        w.submit(_shifted(r, dt))
        if rotate_bytes and i == len(recs) // 2:
            time.sleep(0.3)  # let the writer pass its rotation check with half the records written
    w.close()
    return list(w.paths)


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A real scheduler and two single-threaded workers on loopback, random ports, no dashboards; ended at the end."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard", "--dashboard-address", "127.0.0.1:0"],  # its HTTP server still runs
                              env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    for i in range(2):
        procs.append(subprocess.Popen(
            [str(BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
             "--host", "127.0.0.1", "--name", f"test-worker-{i}"],
            env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    try:
        from distributed import Client

        with Client(address, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """12 captures in two upload directories, and a cell map."""
    base = tmp_path_factory.mktemp("fleet")
    up = base / "uploads"
    (up / "a").mkdir(parents=True)
    (up / "b").mkdir()
    for name in ("clean", "client-mistakes", "drop-delayed", "wrong-id", "slow"):  # 5 as recorded
        shutil.copy(GOLDEN / f"{name}.mcap", up / "a" / f"{name}.mcap")
    copy_capture(GOLDEN / "clean.mcap", up / "b" / "north-clean.mcap", 1, site="north", cell_id="demo")  # RP4xx
    copy_capture(GOLDEN / "duplicate-seq.mcap", up / "b" / "north-dup.mcap", 2, site="north", cell_id="c2")
    copy_capture(GOLDEN / "reset-mid-move.mcap", up / "b" / "south-reset.mcap", 3, site="south", cell_id="c3")
    copy_capture(GOLDEN / "yaml-in-csv-mode.mcap", up / "b" / "south-csv.mcap", 30, site="south")
    parts = copy_capture(GOLDEN / "client-mistakes.mcap", up / "b" / "rot.mcap", 1, rotate_bytes=1,
                         site="east", cell_id="c4")
    assert len(parts) >= 2, parts  # one rotated set = one capture
    copy_capture(GOLDEN / "accept-in-wrong-mode.mcap", base / "whole.mcap", chunk_size=300)  # several chunks
    data = (base / "whole.mcap").read_bytes()
    (up / "b" / "damaged.mcap").write_bytes(data[: len(data) // 3])  # the recorder was killed: RP503
    (up / "b" / "not-mcap.mcap").write_bytes(b"this is not a capture\n" * 10)
    (base / "cells.yaml").write_text(f"demo: {demo_cell_path()}\n")
    return base


def _batch(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", "batch", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=900, env=ENV)


def _check_json(name: str, cell: str | None) -> dict[str, Any]:
    args = ["check", name, "--format", "json"] + (["--cell", cell] if cell else [])
    res = CliRunner().invoke(app, args)
    assert res.exit_code in (0, 1), res.output
    return dict(json.loads(res.stdout))


def _key(f: dict[str, Any]) -> str:
    return json.dumps(f, sort_keys=True)


def test_batch_on_a_real_cluster(cluster: str, fleet: Path) -> None:
    out = fleet / "out"
    uploads = fleet / "uploads"
    res = _batch(str(uploads / "a"), str(uploads / "b"), "--out", str(out), "--scheduler", cluster,
                 "--cell-map", str(fleet / "cells.yaml"), cwd=fleet)
    assert res.returncode == 1, res.stderr  # some captures fail
    assert "12 captures" in res.stdout and "12 checked" in res.stdout, res.stdout
    assert re.search(r"checked 12/12 +[\d,]+ lines/s", res.stderr), res.stderr

    caps = pd.read_parquet(out / "captures.parquet")
    assert len(caps) == 12
    by_name = {Path(c).name: r for c, r in zip(caps["capture"], caps.to_dict("records"), strict=True)}
    assert set(by_name) == {"clean.mcap", "client-mistakes.mcap", "drop-delayed.mcap", "wrong-id.mcap", "slow.mcap",
                            "north-clean.mcap", "north-dup.mcap", "south-reset.mcap", "south-csv.mcap", "rot-*.mcap",
                            "damaged.mcap", "not-mcap.mcap"}
    bad = by_name["not-mcap.mcap"]
    assert bad["verdict"] == "unreadable" and "not an MCAP file" in bad["read_error"]
    damaged = by_name["damaged.mcap"]
    assert damaged["verdict"] == "pass" and len(damaged["read_problems"]) == 1 and damaged["lines"] > 0
    assert by_name["rot-*.mcap"]["site"] == "east" and len(by_name["rot-*.mcap"]["files"]) >= 2
    assert by_name["north-clean.mcap"]["cell"] == str(demo_cell_path().resolve())
    assert set(caps["worker"].dropna()) and len(set(caps["worker"])) == 2  # both workers did some

    # the findings, read back two ways, are those of `check --format json` on each capture
    pandas_rows = pd.read_parquet(out / "findings", dtype_backend="numpy_nullable")  # times in ns stay exact
    import duckdb

    rel = duckdb.connect().sql(f"SELECT * FROM read_parquet('{out}/findings/**/*.parquet', hive_partitioning = true)")
    duck_rows = pd.DataFrame(rel.fetchall(), columns=rel.columns, dtype=object)  # Python ints, no floats
    assert len(pandas_rows) == len(duck_rows) > 0
    for row in caps.to_dict("records"):
        if row["verdict"] == "unreadable":
            assert row["capture"] not in set(pandas_rows["capture"])
            continue
        expected = _check_json(row["capture"], row["cell"] if isinstance(row["cell"], str) else None)
        assert expected["summary"]["error"] == row["errors"] and expected["summary"]["lines"] == row["lines"]
        assert (row["verdict"] == "fail") == (expected["summary"]["error"] > 0)
        want = sorted(map(_key, expected["findings"]))
        for rows in (pandas_rows, duck_rows):
            mine = rows[rows["capture"] == row["capture"]]
            assert sorted(_key(finding_json(r)) for r in mine.to_dict("records")) == want, row["capture"]
            assert set(mine["rules_version"]) <= {row["rules_version"]}
    north = pandas_rows[pandas_rows["capture"].str.endswith("north-dup.mcap")]
    assert set(north["site"]) == {"north"} and set(north["cell_id"]) == {"c2"}
    assert set(north["controller"]) == {"127.0.0.1:9999"} and north["overlay"].isna().all()
    assert "RP503" in set(pandas_rows["code"])

    # the documented DuckDB queries run as written (from the directory holding `fleet/`)
    (fleet / "fleet").unlink(missing_ok=True)
    (fleet / "fleet").symlink_to(out, target_is_directory=True)
    queries = re.findall(r"```sql\n(.*?)```", (ROOT / "docs" / "fleet.md").read_text(), re.S)
    assert len(queries) == 3
    cwd = os.getcwd()
    os.chdir(fleet)
    try:
        results = [duckdb.connect().sql(q).df() for q in queries]
    finally:
        os.chdir(cwd)
    week = results[0]
    assert {"north", "east"} <= set(week["site"]) <= {"north", "east", "south"}  # not the 2023 originals
    assert (week["occurrences"] > 0).all() and not week["capture"].isna().any() if "capture" in week else True
    recent = pandas_rows[(pandas_rows["severity"] == "error") & (pandas_rows["site"] != "unknown")
                         & ~pandas_rows["capture"].str.endswith("south-csv.mcap")]  # 30 days ago: not this week
    assert int(week["occurrences"].sum()) == int(recent["count"].sum())
    rp205 = results[1]
    assert int(rp205["occurrences"].sum()) == int(pandas_rows.loc[pandas_rows["code"] == "RP205", "count"].sum())
    assert set(results[2]["controller"]) == {"127.0.0.1:9999"}

    page = (out / "fleet.html").read_text()
    assert "Captures by verdict" in page and "Top rules across the fleet" in page and "Rules by site" in page
    assert "rapidplan-analyzer report" in page and "<script" not in page

    # a second batch checks nothing new
    res = _batch(str(uploads / "a"), str(uploads / "b"), "--out", str(out), "--scheduler", cluster,
                 "--cell-map", str(fleet / "cells.yaml"), cwd=fleet)
    assert "0 checked, 12 already checked" in res.stdout, res.stdout + res.stderr
    again = pd.read_parquet(out / "captures.parquet")
    assert list(again["checked_by_batch"]) == list(caps["checked_by_batch"])
    assert len(pd.read_parquet(out / "findings")) == len(pandas_rows)

    # one new capture is the only one checked; one changed capture changes verdict on the page
    copy_capture(GOLDEN / "wrong-id.mcap", uploads / "b" / "west-wrong-id.mcap", 0, site="west")
    copy_capture(GOLDEN / "client-mistakes.mcap", uploads / "a" / "clean.mcap")  # same name, new bytes, failing
    res = _batch(str(uploads / "a"), str(uploads / "b"), "--out", str(out), "--scheduler", cluster,
                 "--cell-map", str(fleet / "cells.yaml"), cwd=fleet)
    assert "13 captures (2 checked, 11 already checked)" in res.stdout, res.stdout + res.stderr
    third = pd.read_parquet(out / "captures.parquet")
    fresh = third[third["checked_by_batch"] != caps["checked_by_batch"].iloc[0]]
    assert sorted(Path(c).name for c in fresh["capture"]) == ["clean.mcap", "west-wrong-id.mcap"]
    changed = third[third["capture"].str.endswith("/a/clean.mcap")].iloc[0]
    assert changed["previous_verdict"] == "pass" and changed["verdict"] == "fail"
    page = (out / "fleet.html").read_text()
    section = page.split("Verdict changed in the latest batch", 1)[1].split("<h2>", 1)[0]
    assert "clean.mcap" in section and "west-wrong-id" not in section and "rapidplan-analyzer report" in section
    findings = pd.read_parquet(out / "findings", dtype_backend="numpy_nullable")
    assert "west" in set(findings["site"])
    clean_now = findings[findings["capture"] == changed["capture"]]
    assert sorted(_key(finding_json(r)) for r in clean_now.to_dict("records")) == sorted(
        map(_key, _check_json(changed["capture"], None)["findings"]))


def test_local_cluster_default_and_a_moved_capture_is_not_checked_again(tmp_path: Path) -> None:
    shutil.copy(GOLDEN / "drop-delayed.mcap", tmp_path / "x.mcap")
    res = _batch(str(tmp_path / "x.mcap"), "--out", str(tmp_path / "out"), "--workers", "1", cwd=tmp_path)
    assert res.returncode == 1, res.stderr
    assert "local cluster of 1 worker process, one thread each" in res.stderr and "dashboard: http://127.0.0.1:" in res.stderr
    (tmp_path / "moved").mkdir()
    shutil.move(tmp_path / "x.mcap", tmp_path / "moved" / "x.mcap")
    res = _batch(str(tmp_path / "moved"), "--out", str(tmp_path / "out"), "--workers", "1", cwd=tmp_path)
    assert "(0 checked, 1 already checked)" in res.stdout, res.stdout + res.stderr
    f = pd.read_parquet(tmp_path / "out" / "findings")
    moved = f[f["capture"] == str((tmp_path / "moved" / "x.mcap").resolve())]
    assert len(moved) == len(f[f["capture"] == str((tmp_path / "x.mcap").resolve())]) > 0


@pytest.mark.parametrize(("args", "needle"), [
    (["nowhere.mcap", "--out", "o"], "nowhere.mcap: no such capture file"),
    (["x.mcap", "--out", "o", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "exclude each other"),
    (["x.mcap", "--out", "o", "--scheduler", "127.0.0.1:1"], "expected tcp://HOST:PORT"),
    (["x.mcap", "--out", "o", "--cell-map", "cells.yaml"], "cells.yaml: demo: no such cell file"),
])
def test_bad_arguments_are_one_line_and_exit_2(tmp_path: Path, args: list[str], needle: str) -> None:
    shutil.copy(GOLDEN / "clean.mcap", tmp_path / "x.mcap")
    (tmp_path / "cells.yaml").write_text("demo: missing/cell.yaml\n")
    res = _batch(*args, cwd=tmp_path)
    assert res.returncode == 2 and needle in res.stderr, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr


def test_check_capture_spec_diff_in_the_same_pass_equals_spec_diff() -> None:
    from analyzer.checks.run import check_capture
    from analyzer.checks.specdiff import spec_diff
    from analyzer.protocol.loader import load_spec

    spec = load_spec()
    for name in ("accept-in-wrong-mode", "yaml-in-csv-mode", "drop-delayed"):
        paths = [GOLDEN / f"{name}.mcap"]
        one = check_capture(paths, spec, session=False, spec_diff=True)
        assert one.spec_diff is not None
        assert one.spec_diff.to_json() == spec_diff(paths, spec).to_json()
        assert one.first_ns is not None and one.last_ns is not None and one.last_ns >= one.first_ns


def _site_capture(path: Path) -> Path:
    """A Move at speed 1.5, over rules/' inferred range and within what this site's overlay says it accepts."""
    from analyzer.checks.script import Script, write_capture

    s = Script().open(1)
    s.client(1, "{data: {project_name: demo}, topic: LoadProject, id: 1}")
    s.controller(1, "{topic: LoadProject, type: Response, id: 1, code: 0}")
    s.client(1, "{data: {robot_name: robot1, speed: 1.5, target: home}, topic: Move, id: 2}")
    s.controller(1, "{topic: GetMode, type: Response, id: 2, code: 1004, msg: refused}")
    return write_capture(path, s.close(1).records)


def test_batch_rules_overlay_judges_every_capture_with_it_and_keys_the_cache(tmp_path: Path) -> None:
    _site_capture(tmp_path / "site.mcap")
    overlay = tmp_path / "site.yaml"
    overlay.write_text("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, range: [0.01, 2.0]}]\n")
    out = str(tmp_path / "out")

    def codes() -> set[str]:
        return set(pd.read_parquet(tmp_path / "out" / "findings")["code"])

    res = _batch(str(tmp_path / "site.mcap"), "--out", out, "--workers", "1", cwd=tmp_path)
    assert "RP111" in codes(), res.stderr
    plain = _check_json(str(tmp_path / "site.mcap"), None)
    res = _batch(str(tmp_path / "site.mcap"), "--out", out, "--workers", "1", "--rules-overlay", str(overlay),
                 cwd=tmp_path)
    assert "(1 checked, 0 already checked)" in res.stdout, res.stdout + res.stderr  # another key: checked again
    assert "RP111" not in codes()
    caps = pd.read_parquet(tmp_path / "out" / "captures.parquet")
    assert re.fullmatch(r"site\.yaml@[0-9a-f]{12}", caps["overlay"].iloc[0]), caps["overlay"].iloc[0]
    assert {f["code"] for f in plain["findings"]} - codes() == {"RP111"}  # the overlay's one difference
    res = _batch(str(tmp_path / "site.mcap"), "--out", out, "--workers", "1", "--rules-overlay", str(overlay),
                 cwd=tmp_path)
    assert "(0 checked, 1 already checked)" in res.stdout, res.stdout
    overlay.write_text("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, range: [0.01, 1.0]}]\n")
    res = _batch(str(tmp_path / "site.mcap"), "--out", out, "--workers", "1", "--rules-overlay", str(overlay),
                 cwd=tmp_path)
    assert "(1 checked, 0 already checked)" in res.stdout, res.stdout  # an edited overlay re-judges
    assert "RP111" in codes()

    overlay.write_text("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, range: fast}]\n")
    res = _batch(str(tmp_path / "site.mcap"), "--out", out, "--rules-overlay", str(overlay), cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "facts[0].range" in res.stderr, res.stderr


def test_a_pcap_in_an_upload_directory_is_imported_and_checked(tmp_path: Path) -> None:
    import dpkt
    from test_pcap_formats import _frame, conversation, write_pcap

    (tmp_path / "up").mkdir()
    eth = dpkt.pcap.DLT_EN10MB
    write_pcap(tmp_path / "up" / "cell7.pcap", eth, [_frame(eth, p) for p in conversation()])
    shutil.copy(GOLDEN / "clean.mcap", tmp_path / "up" / "clean.mcap")
    res = _batch(str(tmp_path / "up"), "--out", str(tmp_path / "out"), "--workers", "1", cwd=tmp_path)
    assert "2 captures (2 checked" in res.stdout, res.stdout + res.stderr
    caps = pd.read_parquet(tmp_path / "out" / "captures.parquet")
    row = caps[caps["capture"].str.endswith("cell7.pcap")].iloc[0]
    assert row["verdict"] == "pass" and row["lines"] == 4, row.to_dict()
