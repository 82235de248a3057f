"""`record --site --cell-id`: who recorded what lands in the capture's metadata, and `info` shows it."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

from analyzer.capture import read_metadata
from analyzer.capture.format import FORMAT_VERSION
from tests.processes import wait_listening

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "captures" / "golden"
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=60, env=ENV)


def test_site_and_cell_id_are_recorded_and_shown(tmp_path: Path) -> None:
    peer = socket.create_server(("127.0.0.1", 0))
    threading.Thread(target=lambda: peer.accept()[0].recv(1), daemon=True).start()
    probe = socket.create_server(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    proc = subprocess.Popen(
        [sys.executable, "-m", "analyzer", "record", "--listen", f"127.0.0.1:{port}", "--upstream",
         f"127.0.0.1:{peer.getsockname()[1]}", "--no-live", "--out", "s.mcap", "--site", "plant-3",
         "--cell-id", "weld_07"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    try:
        wait_listening(port, proc)  # listening: the signal handlers are in place
    finally:
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=20)
        peer.close()
    assert proc.returncode == 0, err
    meta = read_metadata([tmp_path / "s.mcap"])[0]
    assert meta["site"] == "plant-3" and meta["cell_id"] == "weld_07" and meta["format_version"] == FORMAT_VERSION
    res = _cli("info", "s.mcap", cwd=tmp_path)
    assert res.returncode == 0 and "site: plant-3  cell id: weld_07" in res.stdout


def test_a_bad_site_name_is_one_line_and_exit_2(tmp_path: Path) -> None:
    res = _cli("record", "--listen", "127.0.0.1:1", "--upstream", "127.0.0.1:2", "--no-live", "--site", "a/b",
               cwd=tmp_path)
    assert res.returncode == 2 and "--site 'a/b'" in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_older_captures_have_no_site_and_still_load(tmp_path: Path) -> None:
    res = _cli("info", str(ROOT / "captures" / "formats" / "v1.mcap"), cwd=tmp_path)
    assert res.returncode == 0 and "site: -  cell id: -" in res.stdout
    res = _cli("info", str(GOLDEN / "clean.mcap"), cwd=tmp_path)
    assert res.returncode == 0 and "site: -" in res.stdout
