"""A damaged capture never gives a traceback: what can be read is checked, the damage is reported (RP503)."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest

from analyzer.capture.reader import ReadReport, read_records
from tests.conftest import ROOT

GOLDEN = ROOT / "captures" / "golden" / "clean.mcap"


def test_random_byte_flips_are_reported_not_raised(tmp_path: Path) -> None:
    src = GOLDEN.read_bytes()
    rng = random.Random(3)
    for i in range(200):
        damaged = bytearray(src)
        for _ in range(rng.randint(1, 4)):
            damaged[rng.randrange(len(damaged))] = rng.randrange(256)
        path = tmp_path / f"d{i}.mcap"
        path.write_bytes(bytes(damaged))
        report = ReadReport()
        records = list(read_records([path], report))  # must not raise
        assert report.records == len(records)


def _capture_with_a_bad_message(path: Path) -> None:
    """Three line messages on the real channel and schema; the middle one's JSON is broken."""
    from mcap.writer import CompressionType, Writer

    from analyzer.capture.codec import encode_line
    from analyzer.capture.format import PROFILE, SCHEMA_ENCODING, SCHEMA_LINE, TOPIC_LINES
    from analyzer.protocol.framer import Line, Terminator
    from analyzer.protocol.records import Direction, LineRecord

    def line(i: int, text: bytes) -> bytes:
        return encode_line(LineRecord(1, Direction.CLIENT, i, Line(i, text, Terminator.CRLF)))

    with path.open("wb") as fh:
        w = Writer(fh, compression=CompressionType.NONE)
        w.start(profile=PROFILE, library="test")
        schema = w.register_schema(SCHEMA_LINE, SCHEMA_ENCODING, b"{}")
        chan = w.register_channel(TOPIC_LINES, "json", schema)
        for i, data in enumerate([line(1, b"{topic: GetMode}"), line(2, b"{topic: GetMode}")[:-9] + b"!!",
                                  line(3, b"{topic: GetMode, data: {x: maybe}}")], 1):
            w.add_message(chan, log_time=i, data=data, publish_time=i)
        w.finish()


def test_damage_reaches_the_user_as_a_finding(tmp_path: Path) -> None:
    path = tmp_path / "bad.mcap"
    _capture_with_a_bad_message(path)
    report = ReadReport()
    assert len(list(read_records([path], report))) == 2  # the good ones before and after the damage
    assert report.incomplete and "damaged message" in report.problems[0]
    r = subprocess.run([sys.executable, "-m", "analyzer", "check", str(path)], capture_output=True, text=True,
                       timeout=120, cwd=ROOT)
    assert "Traceback" not in r.stderr
    assert "RP503" in r.stdout and "damaged message" in r.stdout
    assert "RP115" in r.stdout  # the line after the damage was still checked


@pytest.mark.parametrize("bad", [b'"text":5', b'"connection":"1"', b'"index":null'])
def test_valid_json_of_the_wrong_shape_is_damage(tmp_path: Path, bad: bytes) -> None:
    from mcap.writer import CompressionType, Writer

    from analyzer.capture.codec import encode_line
    from analyzer.capture.format import PROFILE, SCHEMA_ENCODING, SCHEMA_LINE, TOPIC_LINES
    from analyzer.protocol.framer import Line, Terminator
    from analyzer.protocol.records import Direction, LineRecord

    good = encode_line(LineRecord(1, Direction.CLIENT, 1, Line(1, b"{topic: GetMode}", Terminator.CRLF)))
    key = bad.split(b":")[0]
    start = good.index(key)
    end = good.index(b",", start)
    damaged = good[:start] + bad + good[end:]
    path = tmp_path / "shape.mcap"
    with path.open("wb") as fh:
        w = Writer(fh, compression=CompressionType.NONE)
        w.start(profile=PROFILE, library="test")
        chan = w.register_channel(TOPIC_LINES, "json", w.register_schema(SCHEMA_LINE, SCHEMA_ENCODING, b"{}"))
        w.add_message(chan, log_time=1, data=damaged, publish_time=1)
        w.add_message(chan, log_time=2, data=good, publish_time=2)
        w.finish()
    r = subprocess.run([sys.executable, "-m", "analyzer", "check", str(path)], capture_output=True, text=True,
                       timeout=120, cwd=ROOT)
    assert "Traceback" not in r.stderr and "damaged message" in r.stdout
