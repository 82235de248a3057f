"""Every offline command on damaged and hostile input: one line and exit 2, or a true verdict; never a traceback.

How this works: the inputs are a small real capture (written by the real CaptureWriter, several chunks) and
copies of it cut at every offset, with bytes flipped, with huge integers, escape codes and decompression bombs,
plus MCAP files of other tools. The command functions (`analyzer.commands.*`) are called in-process, as typer
calls them, with stdout and stderr captured: thousands of inputs in well under a minute, where one subprocess
each would take ten. A few real subprocess runs at the end pin the exit codes and the one-line errors.

What counts as a true verdict for `check`: FAIL (exit 1) is true when the errors are in what was read; OK
(exit 0) only when the whole data section was read; anything else says DAMAGED / INCOMPLETE / "not a capture"
(exit 2, or exit 0 with INCOMPLETE and the lost tail stated).
"""

from __future__ import annotations

import contextlib
import io
import json
import random
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import typer

from analyzer.capture.writer import CaptureWriter
from analyzer.checks.script import UPSTREAM, Script, write_capture
from analyzer.commands.check import check, spec_diff
from analyzer.commands.diff import diff
from analyzer.commands.export import export
from analyzer.commands.info import info
from analyzer.commands.replay import replay
from analyzer.commands.report import report
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.records import Direction, LineRecord

ROOT = Path(__file__).resolve().parents[1]
SESSION = "2023-11-14T22:13:20.000Z"


# ------------------------------------------------------------------------------------------------ inputs


def _small_failing(path: Path) -> Path:
    """Four lines, two errors (wrong id, missing DelayedResponse), five chunks: every record kind is present."""
    s = (Script().open(1).client(1, "{topic: GetMode, id: 1}")
         .controller(1, "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}")
         .client(1, "{topic: Move, id: 2, data: {robot_name: robot1, target: home}}")
         .controller(1, "{topic: Move, type: Response, id: 3, data: {seq: 1}}").close(1))
    w = CaptureWriter(path, {"listen": "127.0.0.1:0", "upstream": UPSTREAM, "session_start": SESSION},
                      foxglove_log=False, chunk_size=200)
    for r in s.records:
        w.submit(r)
    w.close()
    return path


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _small_failing(tmp_path_factory.mktemp("small") / "small.mcap")


def _data_end(data: bytes) -> int:
    """Offset just past the DataEnd record: truncating beyond it loses only the summary."""
    from analyzer.capture.reader import _REC

    pos = 8
    while pos + 9 <= len(data):
        op, length = _REC.unpack_from(data, pos)
        pos += 9 + length
        if op == 0x0F:
            return pos
    raise AssertionError("no DataEnd")


# ------------------------------------------------------------------------------------------------ harness


class Outcome:
    def __init__(self, code: int | None, out: str, err: str, error: BaseException | None) -> None:
        self.code, self.out, self.err, self.error = code, out, err, error

    def __repr__(self) -> str:
        return f"Outcome(code={self.code}, err={self.err[-300:]!r}, error={self.error!r})"


def run(command: Callable[..., None], *args: Any, **kwargs: Any) -> Outcome:
    """Call a command function as typer would; an exception other than typer.Exit is a traceback."""
    out, err = io.StringIO(), io.StringIO()
    code: int | None = 0
    error = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            command(*args, **kwargs)
        except typer.Exit as e:
            code = e.exit_code
        except SystemExit as e:  # pragma: no cover - a command must not call sys.exit
            code, error = None, e
        except BaseException as e:
            code, error = None, e
    return Outcome(code, out.getvalue(), err.getvalue(), error)


def check_json(path: Path | str) -> Outcome:
    return run(check, str(path), fmt="json")


def _assert_sane(o: Outcome, what: str) -> None:
    assert o.error is None, f"{what}: traceback {o.error!r}"
    assert o.code in (0, 1, 2), f"{what}: exit {o.code}"
    if o.code == 2 and not o.out:
        lines = o.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("rapidplan-analyzer: "), f"{what}: {o.err!r}"
    assert "\x1b" not in o.out and "\x1b" not in o.err, f"{what}: raw ESC on the terminal"


def _verdict(o: Outcome) -> str:
    """complete / incomplete / damaged / refused, from `check --format json`."""
    if o.code == 2 and not o.out:
        return "refused"
    return str(json.loads(o.out).get("read", {"state": "complete"})["state"])


# ------------------------------------------------------------------------------------------------ truncation


def test_check_truncated_at_every_offset(small: Path, tmp_path: Path) -> None:
    """Cut at every byte of the data section (and every 8th of the summary): never a traceback, never OK
    before the whole data section is there, and the errors are reported whenever their chunk survived."""
    data = small.read_bytes()
    end = _data_end(data)
    offsets = list(range(0, end + 1)) + list(range(end + 1, len(data), 8))
    seen: Counter[str] = Counter()
    path = tmp_path / "cut.mcap"
    for off in offsets:
        path.write_bytes(data[:off])
        o = check_json(path)
        _assert_sane(o, f"cut at {off}")
        v = _verdict(o)
        seen[v] += 1
        if off < end:
            assert v != "complete", f"cut at {off} of {end}: checked as a complete capture"
            assert o.code != 0 or v == "incomplete", f"cut at {off}: exit 0 on {v}"
        else:
            assert v == "complete" and o.code == 1, f"cut at {off} (after DataEnd): {o}"
    assert seen["refused"] and seen["incomplete"] and seen["complete"], seen


def test_reader_truncated_at_every_offset(small: Path, tmp_path: Path) -> None:
    """The reader alone at every offset of the data section (every 4th of the summary): it never raises and
    always accounts for the cut."""
    from analyzer.capture.reader import ReadReport, read_records

    data = small.read_bytes()
    end = _data_end(data)
    path = tmp_path / "cut.mcap"
    full = len(list(read_records([small])))
    for off in [*range(end + 1), *range(end + 1, len(data) + 1, 4)]:
        path.write_bytes(data[:off])
        rep = ReadReport()
        got = len(list(read_records([path], rep)))
        if off < end:
            assert rep.incomplete and got <= full, off
            assert rep.problems and (rep.bytes_unread > 0 or off < 8 or "no summary" in rep.problems[0]), (off, rep)
        else:
            assert not rep.incomplete and got == full, (off, rep)


def test_other_commands_on_truncations(small: Path, tmp_path: Path) -> None:
    data = small.read_bytes()
    end = _data_end(data)
    good = tmp_path / "good.mcap"
    good.write_bytes(data)
    path = tmp_path / "cut.mcap"
    for off in range(0, end + 1, 5):
        path.write_bytes(data[:off])
        for name, o in (
            ("info", run(info, str(path))),
            ("spec-diff", run(spec_diff, str(path), fmt="text")),
            ("export", run(export, [str(path)], output=tmp_path / "t.csv")),
            ("export --raw", run(export, [str(path)], raw=True, connection=1, output=tmp_path / "raw.bin")),
            ("diff", run(diff, str(good), str(path))),
        ):
            _assert_sane(o, f"{name} cut at {off}")
            if off < end and name in ("info", "export", "spec-diff"):
                assert o.code == 2 or "INCOMPLETE" in o.out + o.err or '"incomplete"' in o.out, (name, off, o)


def test_report_and_replay_on_truncations(small: Path, tmp_path: Path) -> None:
    """The HTML report and a replay to the in-process simulator cost more: every 41st offset."""
    data = small.read_bytes()
    path = tmp_path / "cut.mcap"
    for off in range(0, _data_end(data), 60):
        path.write_bytes(data[:off])
        o = run(report, str(path), output=tmp_path / "r.html")
        _assert_sane(o, f"report cut at {off}")
        assert "PASS" not in o.out, f"report cut at {off}: {o.out}"
        o = run(replay, str(path), upstream="sim", live=False, out=tmp_path / f"replay-{off}.mcap")
        _assert_sane(o, f"replay cut at {off}")


# ------------------------------------------------------------------------------------------------ bit flips


def test_flipped_copies_of_a_failing_capture_never_check_ok(small: Path, tmp_path: Path) -> None:
    """Random byte changes anywhere: FAIL (the errors were read), or DAMAGED / refused. CRCs catch every
    change inside a chunk; framing checks catch changed lengths and opcodes outside."""
    data = small.read_bytes()
    rng = random.Random(13)
    path = tmp_path / "flip.mcap"
    seen: Counter[str] = Counter()
    for i in range(600):
        b = bytearray(data)
        for _ in range(rng.choice((1, 1, 1, 2, 4))):
            pos = rng.randrange(len(b))
            b[pos] ^= 1 << rng.randrange(8) if i % 2 else rng.randrange(1, 256)
        path.write_bytes(bytes(b))
        o = check_json(path)
        _assert_sane(o, f"flip {i}")
        assert o.code != 0, f"flip {i}: a failing capture checked OK: {o.out[-400:]}"
        seen[_verdict(o)] += 1
    assert seen["damaged"] and seen["complete"], seen


def test_other_commands_on_flips(small: Path, tmp_path: Path) -> None:
    data = small.read_bytes()
    rng = random.Random(7)
    good = tmp_path / "good.mcap"
    good.write_bytes(data)
    path = tmp_path / "flip.mcap"
    for i in range(80):
        b = bytearray(data)
        b[rng.randrange(len(b))] ^= rng.randrange(1, 256)
        path.write_bytes(bytes(b))
        for name, o in (
            ("info", run(info, str(path))),
            ("spec-diff", run(spec_diff, str(path), fmt="json")),
            ("export", run(export, [str(path)], output=tmp_path / "t.csv")),
            ("diff", run(diff, str(path), str(good))),
            ("check text", run(check, str(path))),
            ("check junit", run(check, str(path), fmt="junit")),
        ):
            _assert_sane(o, f"{name} flip {i}")


# ------------------------------------------------------------------------------------------------ hostile files


def _mcap(path: Path, messages: list[tuple[str, bytes]], profile: str = "rapidplan-analyzer",
          metadata: bool = True) -> Path:
    """A hand-made MCAP through the mcap library: our channels, any payloads."""
    from mcap.writer import CompressionType, Writer

    from analyzer.capture.format import METADATA_NAME, SCHEMA_ENCODING

    with path.open("wb") as fh:
        w = Writer(fh, compression=CompressionType.ZSTD)
        w.start(profile=profile, library="test")
        if metadata:
            w.add_metadata(METADATA_NAME, {"format_version": "1", "session_start": SESSION})
        chans: dict[str, int] = {}
        for i, (topic, payload) in enumerate(messages, 1):
            if topic not in chans:
                chans[topic] = w.register_channel(topic, "json", w.register_schema(topic, SCHEMA_ENCODING, b"{}"))
            w.add_message(chans[topic], log_time=1_700_000_000_000_000_000 + i, data=payload,
                          publish_time=1_700_000_000_000_000_000 + i)
        w.finish()
    return path


def _line_json(conn: int | str, index: int | str, text: str, direction: str = "client") -> bytes:
    return json.dumps({"connection": conn, "direction": direction, "index": index, "text": text,
                       "terminator": "crlf", "oversize": False, "complete": True, "offset": 0}).encode()


HOSTILE: dict[str, Callable[[Path], Path]] = {
    "empty": lambda p: (p.write_bytes(b""), p)[1],
    "random": lambda p: (p.write_bytes(random.Random(1).randbytes(3000)), p)[1],
    "text": lambda p: (p.write_text("{topic: GetMode, id: 1}\r\n"), p)[1],
    "magic-then-garbage": lambda p: (p.write_bytes(b"\x89MCAP0\r\n" + random.Random(2).randbytes(2000)), p)[1],
    "magic-only": lambda p: (p.write_bytes(b"\x89MCAP0\r\n"), p)[1],
    "foreign-mcap": lambda p: _mcap(p, [("/tf", b'{"x": 1}'), ("/rosout", b"{}")], profile="ros2",
                                    metadata=False),
    "connection-2^62": lambda p: _mcap(p, [("/rapidplan/lines", _line_json(2**62, 1, "{topic: GetMode, id: 1}"))]),
    "index-2^70": lambda p: _mcap(p, [("/rapidplan/lines", _line_json(1, 2**70, "{topic: GetMode, id: 1}"))]),
    "negative-index": lambda p: _mcap(p, [("/rapidplan/lines", _line_json(1, -5, "{topic: GetMode, id: 1}"))]),
    "string-connection": lambda p: _mcap(p, [("/rapidplan/lines", _line_json("1", 1, "x"))]),
    "non-latin1-text": lambda p: _mcap(p, [("/rapidplan/lines", _line_json(1, 1, "\u20ac"))]),
    "gap-of-strings": lambda p: _mcap(p, [("/rapidplan/gaps", b'{"connection": 1, "direction": null, '
                                           b'"lines_lost": "many", "bytes_lost": 1, "reason": "x"}')]),
    "event-reason-int": lambda p: _mcap(p, [("/rapidplan/connections", b'{"connection": 1, "kind": "close", '
                                             b'"client": "a:1", "upstream": "b:2", "closed_by": "client", '
                                             b'"reason": 7}')]),
    "json-array": lambda p: _mcap(p, [("/rapidplan/lines", b"[1, 2, 3]")]),
    "huge-json-int": lambda p: _mcap(p, [("/rapidplan/lines", _line_json(1, 1, "x").replace(b'"index": 1',
                                                                                            b'"index": ' + b"9" * 5000))]),
}


@pytest.mark.parametrize("kind", sorted(HOSTILE))
def test_hostile_files(kind: str, tmp_path: Path, small: Path) -> None:
    path = HOSTILE[kind](tmp_path / f"{kind}.mcap")
    outcomes = {
        "check": check_json(path),
        "check text": run(check, str(path)),
        "check junit": run(check, str(path), fmt="junit"),
        "check sarif": run(check, str(path), fmt="sarif"),
        "report": run(report, str(path), output=tmp_path / "r.html"),
        "info": run(info, str(path)),
        "export": run(export, [str(path)], output=tmp_path / "t.csv"),
        "export --raw": run(export, [str(path)], raw=True, connection=1, output=tmp_path / "raw.bin"),
        "spec-diff": run(spec_diff, str(path)),
        "diff": run(diff, str(small), str(path)),
        "replay": run(replay, str(path), upstream="sim", live=False, out=tmp_path / "replay.mcap"),
    }
    for name, o in outcomes.items():
        _assert_sane(o, f"{name} on {kind}")
        # None of these is a capture with traffic in it: every command says so (exit 2); none says OK/PASS.
        assert o.code == 2, f"{name} on {kind}: exit {o.code}: {o.out[-300:]} {o.err[-300:]}"
        assert "OK" not in o.out.split() and "PASS" not in o.out, f"{name} on {kind}: {o.out[-300:]}"


def test_foreign_mcap_is_named(tmp_path: Path) -> None:
    o = check_json(HOSTILE["foreign-mcap"](tmp_path / "ros.mcap"))
    assert o.code == 2 and "not a rapidplan-analyzer capture" in o.err and "'ros2'" in o.err
    o = check_json(HOSTILE["magic-then-garbage"](tmp_path / "g.mcap"))
    assert o.code == 2 and "not a capture" in o.err


def test_connection_2_62_is_damage_not_a_traceback(tmp_path: Path) -> None:
    """The probe's ArrowInvalid: the line is refused at decoding, where the checker and tables never see it."""
    path = _mcap(tmp_path / "big.mcap", [("/rapidplan/lines", _line_json(2**62, 1, "{topic: GetMode, id: 1}")),
                                         ("/rapidplan/lines", _line_json(1, 1, "{topic: GetMode, id: 1}"))])
    o = run(check, str(path))
    text = " ".join(o.out.split())  # rich wraps long lines
    assert o.code == 2 and "DAMAGED" in text and "1 damaged message(s) skipped" in text, o
    o = run(report, str(path), output=tmp_path / "r.html")
    assert o.error is None and "PASS" not in o.out


@pytest.mark.parametrize("junk", ["[1, 2]", '{"findings": 5}', '{"findings": [{"severity": 5, "count": "x"}]}',
                                  '"text"', "null", "{", '[{"code": "RP113", "severity": "error", "count": []}]'])
def test_report_findings_file_of_the_wrong_shape(tmp_path: Path, small: Path, junk: str) -> None:
    f = tmp_path / "findings.json"
    f.write_text(junk)
    o = run(report, str(small), output=tmp_path / "r.html", findings=f)
    _assert_sane(o, junk)
    assert o.code == 2 and str(f) in o.err


# ------------------------------------------------------------------------------------------------ bombs


def _bomb(path: Path, chunks: int, size: int, declared: int | None = None) -> Path:
    """Chunks of zstd-compressed zeros in an otherwise valid capture (the chunk records written by hand)."""
    import struct
    import zlib

    import zstandard
    from mcap.writer import Writer

    from analyzer.capture.format import METADATA_NAME

    zeros = b"\0" * size
    frame = zstandard.ZstdCompressor(level=1).compress(zeros)
    crc = zlib.crc32(zeros)
    del zeros
    with path.open("wb") as fh:
        w = Writer(fh)
        w.start(profile="rapidplan-analyzer", library="test")
        w.add_metadata(METADATA_NAME, {"format_version": "1", "session_start": SESSION})
        w.flush()
        for _ in range(chunks):
            usize = size if declared is None else declared
            body = struct.pack("<QQQI", 0, 0, usize, crc)
            body += struct.pack("<I", 4) + b"zstd" + struct.pack("<Q", len(frame)) + frame
            fh.write(struct.pack("<BQ", 0x06, len(body)) + body)
        fh.write(struct.pack("<BQI", 0x0F, 4, 0))
    return path


@pytest.mark.parametrize(("chunks", "size", "declared"), [
    (1, 256 << 20, None),  # declares 256 MiB: over the per-chunk cap, never decompressed
    (1, 256 << 20, 1000),  # declares 1000 bytes, holds 256 MiB: read stops at 1001
    (30, 30 << 20, None),  # 30 chunks just under the per-chunk cap: the total cap stops it
])
def test_decompression_bombs_are_capped(tmp_path: Path, chunks: int, size: int, declared: int | None) -> None:
    path = _bomb(tmp_path / "bomb.mcap", chunks, size, declared)
    assert path.stat().st_size < 400_000
    t = time.perf_counter()
    o = check_json(path)
    took = time.perf_counter() - t
    assert o.error is None and o.code == 2, o
    assert took < 10, f"{took:.1f} s"


@pytest.mark.skipif(sys.platform == "win32", reason="peak RSS through the resource module (POSIX)")
def test_bomb_memory_in_a_real_process(tmp_path: Path) -> None:
    """The probe's 32 KB bomb took 1.2 GB: a real `check` process now stays far below that."""
    path = _bomb(tmp_path / "bomb.mcap", 40, 30 << 20)
    # The peak of this process's own memory: VmHWM belongs to the address space exec made, whereas ru_maxrss
    # survives exec and starts at the forking parent's size (a pytest process hundreds of MB into the suite).
    code = ("import resource, sys\nfrom analyzer.cli import app\nsys.argv = ['rapidplan-analyzer', 'check', "
            f"{str(path)!r}]\ntry:\n    app()\nexcept SystemExit as e:\n    rc = e.code\n"
            "try:\n    kb = next(int(ln.split()[1]) for ln in open('/proc/self/status') if ln.startswith('VmHWM:'))\n"
            "except (OSError, StopIteration):\n    kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
            "print(kb, file=sys.stderr)\nsys.exit(rc)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    peak_mb = int(r.stderr.strip().splitlines()[-1]) / 1024
    assert peak_mb < 600, f"peak RSS {peak_mb:.0f} MB"


# ------------------------------------------------------------------------------------------------ escapes, junit

ESCAPES = ["\x1b[2J\x1b[H", "\x1b]0;pwned\x07", "\x1b]52;c;ZWNobyBoaQ==\x07", "\x9b31m", "\u202eevil", "\x00\x7f"]


def _escape_capture(path: Path) -> Path:
    s = Script().open(1)
    for i, esc in enumerate(ESCAPES, 1):
        s.client(1, f"{{topic: GetMode, id: {i}}}")
        s.controller(1, f"{{topic: GetMode, type: Response, id: {i + 100}, data: {{mode: {esc}CONFIG}}}}"
                     .encode("latin-1", "replace") + b"\r\n")
    s.close(1)
    return write_capture(path, s.records)


def test_controller_escape_codes_are_shown_not_obeyed(tmp_path: Path) -> None:
    path = _escape_capture(tmp_path / "esc.mcap")
    for fmt in ("text", "json", "junit", "sarif"):
        o = run(check, str(path), fmt=fmt)
        assert o.error is None and o.code == 1
        assert "\x1b" not in o.out and "\x9b" not in o.out and "\u202e" not in o.out, fmt
    o = run(check, str(path))
    assert "\\x1b[2J" in o.out  # shown, escaped
    for name, o in (("info", run(info, str(path))), ("spec-diff", run(spec_diff, str(path))),
                    ("diff", run(diff, str(path), str(path)))):
        assert o.error is None and "\x1b" not in o.out + o.err, name


JUNIT_XSD = Path(__file__).parent / "data" / "junit.xsd"


def _junit_schema() -> Any:
    lxml = pytest.importorskip("lxml.etree")
    return lxml.XMLSchema(lxml.parse(str(JUNIT_XSD)))


def test_junit_validates_against_the_xsd(tmp_path: Path, small: Path) -> None:
    from lxml import etree

    schema = _junit_schema()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(small.read_bytes()[:1600])
    inputs = [_escape_capture(tmp_path / "esc.mcap"), small, cut,
              _mcap(tmp_path / "big.mcap", [("/rapidplan/lines", _line_json(2**62, 1, "x")),
                                            ("/rapidplan/lines", _line_json(1, 1, "{topic: GetMode, id: 1}"))])]
    for capture in inputs:
        o = run(check, str(capture), fmt="junit")
        assert o.error is None and o.code in (0, 1, 2), o
        doc = etree.fromstring(o.out.encode("utf-8"))  # strict XML 1.0: control characters would fail here
        schema.assertValid(doc)
    doc = etree.fromstring(run(check, str(cut), fmt="junit").out.encode())
    assert doc.get("errors") == "1" and doc.find("testcase/error") is not None


# ------------------------------------------------------------------------------------------------ sessions, kill


def test_directory_of_two_sessions_is_refused(tmp_path: Path) -> None:
    d = tmp_path / "mixed"
    d.mkdir()
    s = Script().open(1).client(1, "{topic: GetMode, id: 1}").close(1)
    write_capture(d / "a.mcap", s.records, session_start="2026-01-01T10:00:00.000Z")
    write_capture(d / "b.mcap", s.records, session_start="2026-01-02T11:00:00.000Z")
    for name, o in (("check", check_json(d)), ("info", run(info, str(d))), ("export", run(export, [str(d)])),
                    ("spec-diff", run(spec_diff, str(d))), ("report", run(report, str(d), output=tmp_path / "r.html")),
                    ("diff", run(diff, str(d), str(d / "a.mcap")))):
        assert o.code == 2 and "2 recording sessions" in o.err, (name, o)
    assert check_json(f"{d}/a*.mcap").code == 0  # one session's files, as the error suggests


_WRITER_SCRIPT = """
import sys, time
from analyzer.protocol.records import Direction, LineRecord, ConnectionEvent, ConnectionEventKind
from analyzer.capture.writer import CaptureWriter
from analyzer.protocol.framer import Line, Terminator
w = CaptureWriter(sys.argv[1], {"listen": "x", "upstream": "y"})
w.submit(ConnectionEvent(1, time.time_ns(), ConnectionEventKind.OPEN, "127.0.0.1:1", "127.0.0.1:2"))
i = 0
while True:
    i += 1
    w.submit(LineRecord(1, Direction.CLIENT, time.time_ns(), Line(i, b"{topic: GetMode, id: %d}" % i,
                                                                     Terminator.CRLF)))
    if i == 50:
        print("writing", flush=True)
    time.sleep(0.002)
"""


def test_after_sigkill_info_and_check_state_the_lost_tail(tmp_path: Path) -> None:
    """A real writer process killed with SIGKILL mid-session: `info` and `check` say when the lost tail
    starts, instead of "gaps: 0"."""
    path = tmp_path / "killed.mcap"
    p = subprocess.Popen([sys.executable, "-c", _WRITER_SCRIPT, str(path)], stdout=subprocess.PIPE, cwd=ROOT,
                         text=True)
    try:
        assert p.stdout is not None and p.stdout.readline().strip() == "writing"
        time.sleep(1.3)
    finally:
        p.kill()
        p.wait(10)
    o = run(info, str(path))
    assert o.code == 0 and "INCOMPLETE" in o.out and "lost tail" in o.out, o.out
    assert "gaps: 0 (0 lines not recorded); INCOMPLETE" in o.out
    o = run(check, str(path))
    assert o.code != 0 or "INCOMPLETE" in o.out
    assert "lost tail" in o.out and "OK" not in o.out.split(), o.out


# ------------------------------------------------------------------------------------------------ real processes


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)


def test_real_processes_exit_codes(tmp_path: Path, small: Path) -> None:
    """The exit codes and one-line errors as a shell sees them, for the probe's cases."""
    empty = HOSTILE["empty"](tmp_path / "empty.mcap")
    rnd = HOSTILE["random"](tmp_path / "random.mcap")
    foreign = HOSTILE["foreign-mcap"](tmp_path / "ros.mcap")
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(small.read_bytes()[:800])  # inside the first chunk: nothing readable
    for args in (("check", str(foreign)), ("check", str(cut)), ("export", str(empty)), ("export", str(rnd))):
        r = _cli(*args)
        assert r.returncode == 2 and "Traceback" not in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)
    cut.write_bytes(small.read_bytes()[:2000])  # the two error lines are cut off: INCOMPLETE, not OK
    r = _cli("check", str(cut))
    assert r.returncode == 0 and "INCOMPLETE" in r.stdout and "lost tail" in r.stdout, r.stdout
    r = _cli("check", str(small))
    assert r.returncode == 1 and "FAIL" in r.stdout


def test_line_records_with_every_byte(tmp_path: Path) -> None:
    """Every byte value in line text: latin-1 round trip, escaped on the terminal, never a traceback."""
    s = Script().open(1)
    recs = list(s.records)
    recs.append(LineRecord(1, Direction.CONTROLLER, s.t + 1, Line(1, bytes(range(256)), Terminator.CRLF)))
    path = write_capture(tmp_path / "bytes.mcap", recs)
    for fmt in ("text", "json", "junit", "sarif"):
        o = run(check, str(path), fmt=fmt)
        assert o.error is None and "\x1b" not in o.out, fmt
