"""`record --foxglove-ws HOST:PORT`: the proxy's traffic served live over the Foxglove WebSocket protocol.

How this works: `FoxgloveLive` is a proxy tap (analyzer/proxy/tap.py). Its hooks only append the record to a
bounded deque (O(1), never blocks, never raises); a sender thread wakes every 20 ms, turns what is queued into
the same `/rapidplan/log` messages the export writes (topics.Conversation) and logs them on a foxglove.Context
of its own, which the SDK's WebSocket server (Rust threads, subprotocol foxglove.websocket.v1) serves to every
subscribed client. The server binds only to the HOST:PORT given, when the command starts, before anything
listens for the cell (so a port in use fails the command at once, with nothing recorded yet).

Findings, mode and robot state come from the live checker: `wrap_checker` hands the live checker a console that
is also this tap's (`_TeeConsole`), so every note it prints (a finding's first occurrence in full, then the
counts at 10, 100, ...) is also a foxglove.Log on `/rapidplan/findings`, every mode it reports is a
`/rapidplan/mode` value, and each robot's state words (connected, control, preset) as its tracker follows them
are values on the robot's own topic, as in the export.

With a cell model (`record --cell`) the view also serves the cell's channels (analyzer/foxglove/cellview.py, as
the export writes them: URDF, link geometry, obstacles and boxes, each robot's frames and joint states), and the
robots move as the live checker's kinematic replay (in its child process, with the same cell) learns where they
are: at once for each configuration a reply reports (the client's own GetJointConfiguration, or the
`--observe-joints` poller's while a move runs), and for each finished move its samples along the path the RP4xx
rules checked, at its DelayedResponse (a move's path is known only then; nothing is drawn ahead of the
evidence). The forward kinematics run here, on the sender thread. A viewer that subscribes late gets the cell's
geometry, the boxes and each robot's last configuration again at its subscription.

The proxy hands its taps chunks as read; the sender thread frames them into lines (`ChunkFramer`), so the
forwarding process does not. Bounds: the queue (analyzer.capture.queue, the recorder's) holds at most
`queue_size` records; beyond that chunks are skipped, cut at line ends, and the lines counted (said once in the
console, a gap in the view, and the total at stop); each client's backlog is the SDK's (`message_backlog_size`, oldest dropped).
Forwarding and recording never wait for any of this; a failure in the sender is said once and the tap goes quiet.
"""

from __future__ import annotations

import contextlib
import re
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import foxglove
import numpy as np
from foxglove.websocket import ServerListener

from analyzer.capture.queue import RecordQueue
from analyzer.foxglove.topics import Conversation, mode_message, timestamp
from analyzer.protocol.records import ChunkFramer, ChunkRecord, ConnectionEvent, GapRecord
from analyzer.proxy.tap import Console, NoteLevel, ProxyInfo, Tap

_SEND_SECONDS = 0.02
_AGAIN_SECONDS = 1.0  # the mode and robot states are sent again this often, for a viewer that connects late
_SLICE = 64  # messages built between voluntary GIL releases
_FINDING = re.compile(r"^(RP\d{3}) (\S+)(?: \[(\w+)\])?(?: conn (\d+)(?: (client|controller))?(?: line (\d+))?)?")
_LEVELS = {NoteLevel.INFO: foxglove.messages.LogLevel.Info, NoteLevel.WARNING: foxglove.messages.LogLevel.Warning,
           NoteLevel.ERROR: foxglove.messages.LogLevel.Error}
_NOTE = object()  # queue tag: (tag, text, level, time)
_MODE = object()
_ROBOTS = object()
_MOTION = object()
_BOXES = object()


class FoxgloveLive(Tap):
    """Serves lines (and, through `wrap_checker`, findings and mode) to Foxglove clients."""

    def __init__(self, host: str, port: int, queue_size: int = 100_000, message_backlog: int = 4096,
                 cell: Any = None) -> None:
        self.context = foxglove.Context()
        self.conv = Conversation(self.context)
        self.view: Any = None  # analyzer.foxglove.cellview.CellView with a cell model
        if cell is not None:
            from analyzer.foxglove.cellview import CellView

            self.view = CellView(cell, self.context)
        # Binds now (raises OSError-like errors the command reports): only where told, before the proxy listens.
        self.server = foxglove.start_server(name="rapidplan-analyzer", host=host, port=port, context=self.context,
                                            message_backlog_size=message_backlog,
                                            server_listener=_Subscriptions(self) if cell is not None else None)
        self.port = self.server.port
        self.host = host
        self.queue_size = queue_size
        self.console: Console | None = None
        self._records = RecordQueue(queue_size, 64 * 1024 * 1024, "the Foxglove view was behind")
        self._q: deque[Any] = self._records.items
        self._framer = ChunkFramer()  # the sender thread's
        self._stop = threading.Event()
        self._off = False
        self._said_behind = False
        self._mode: str | None = None  # the last mode and robot rows, sent again every _AGAIN_SECONDS
        self._rows: dict[str, Any] = {}
        self._again_at = 0.0
        self._robot_q: dict[str, np.ndarray] = {}  # each robot's last configuration shown
        self._cell_again_at: float | None = None  # when to send the cell's state again (a viewer subscribed)
        self._thread = threading.Thread(target=self._send_loop, name="foxglove-live", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    # ------------------------------------------------------------------------------------------ hooks (loop)

    @property
    def skipped(self) -> int:
        """Lines not sent live (in the gap records queued so far)."""
        return self._records.lines_lost

    def chunk(self, record: ChunkRecord) -> None:
        if not self._off:
            self._records.submit(record)

    def connection(self, event: ConnectionEvent) -> None:
        if not self._off:
            self._records.keep(event)  # rare; kept (after the gaps before it) so a viewer sees every open and close

    def gap(self, record: GapRecord) -> None:
        if not self._off:
            self._records.keep(record)

    def running(self, info: ProxyInfo) -> None:
        self._note(f"foxglove: serving {self.url} (Foxglove: Open connection -> Foxglove WebSocket)",
                   NoteLevel.INFO)

    def done(self) -> None:
        """The proxy stopped: deliver what is queued (briefly), then stop the server."""
        self._records.flush_lost(bounded=False, final=True)
        self._stop.set()
        self._thread.join(2.0)
        with contextlib.suppress(Exception):
            self.server.stop()
        if self.skipped:
            self._note(f"foxglove: {self.skipped:,} lines were not sent live (the viewer was behind; the capture "
                       "holds them all)", NoteLevel.WARNING)

    # ------------------------------------------------------------------------------------------ from the checker

    def finding_note(self, text: str, level: NoteLevel) -> None:
        """A live checker note (any thread): queued like a record, published in order with the lines."""
        if not self._off:
            self._q.append((_NOTE, text, level, time.time_ns()))

    def set_mode(self, mode: str) -> None:
        if not self._off:
            self._q.append((_MODE, mode, None, time.time_ns()))

    def set_robots(self, rows: dict[str, Any]) -> None:
        """Each robot's state as the live checker's tracker follows it (checks.modes.robot_rows)."""
        if not self._off:
            self._q.append((_ROBOTS, rows, None, time.time_ns()))

    def set_motion(self, rows: list[list[Any]]) -> None:
        """Configurations as the live checker's replay learned them: [robot, time_ns, joints mm/deg]."""
        if not self._off and self.view is not None:
            self._q.append((_MOTION, rows, None, time.time_ns()))

    def set_boxes(self, boxes: dict[str, list[Any]]) -> None:
        """The cell's boxes as the session changed them: name -> [size mm, pose 4x4 mm]."""
        if not self._off and self.view is not None:
            self._q.append((_BOXES, boxes, None, time.time_ns()))

    def subscribed(self) -> None:
        """A viewer subscribed to a channel (the server's thread): the cell's state again, once for the burst of
        subscriptions a viewer makes when it connects."""
        if not self._off and self.view is not None and self._cell_again_at is None:
            self._cell_again_at = time.monotonic() + 0.1  # after the rest of the burst's subscriptions

    # ------------------------------------------------------------------------------------------ sender thread

    def _send_loop(self) -> None:
        q = self._q
        try:
            if self.view is not None:
                self.view.start(time.time_ns())
            while True:
                stopping = self._stop.is_set()
                if not q:
                    if stopping:
                        return
                    self._again()
                    time.sleep(_SEND_SECONDS)
                    continue
                n = 0
                while q:
                    self._publish(q.popleft())
                    n += 1
                    if n % _SLICE == 0:
                        time.sleep(0)  # let the event loop have the GIL
                self._again()  # also under steady traffic, when the queue is never found empty
                if (self.skipped or self._records.losing) and not self._said_behind:
                    self._said_behind = True
                    self._note("foxglove: the live view is behind the traffic; some lines were not sent (the "
                               "capture holds them all)", NoteLevel.WARNING)
                if not stopping:
                    time.sleep(_SEND_SECONDS)
        except Exception as e:  # never reaches the proxy
            self._off = True
            q.clear()
            self._note(f"FOXGLOVE LIVE VIEW STOPPED ({e!r}); still forwarding and recording", NoteLevel.ERROR)

    def _publish(self, item: Any) -> None:
        if type(item) is tuple:
            tag, text, level, t = item
            if tag is _MODE:
                self._mode = text
                self.conv.mode.log(_json(mode_message(text)), log_time=t)
                return
            if tag is _ROBOTS:
                self._rows = text
                self.conv.robot_rows(text, t)
                return
            if tag is _MOTION:
                for robot, at, joints in text:
                    q = np.asarray(joints, dtype=float)
                    if self.view.sample(robot, int(at), q):
                        self._robot_q[robot] = q
                return
            if tag is _BOXES:
                self.view.update_boxes({n: (np.asarray(size, dtype=float), np.asarray(pose, dtype=float))
                                        for n, (size, pose) in text.items()}, t)
                return
            m = _FINDING.match(text)
            if m is None:  # a note about the checker itself: in the conversation, where it happened
                self.conv.log.log(foxglove.messages.Log(timestamp=timestamp(t), level=_LEVELS[level], message=text,
                                                        name="rapidplan-analyzer"), log_time=t)
                return
            code, rule, _, conn, direction, line = m.groups()
            where = f"#{conn} {direction}" if conn and direction else (f"#{conn}" if conn else "capture")
            self.conv.findings.log(foxglove.messages.Log(
                timestamp=timestamp(t), level=_LEVELS[level], message=text, name=f"{code} {rule}", file=where,
                line=int(line) if line else 0), log_time=t)
            return
        self._records.consumed(item)
        for framed in self._framer.feed(item):
            self.conv.record(framed)  # type: ignore[arg-type]  # lines, events, gaps

    def _again(self) -> None:
        """State panels show the last value they received: a viewer that subscribed after a change still gets it
        within a second."""
        now = time.monotonic()
        if self._cell_again_at is not None and now >= self._cell_again_at:
            self._cell_again_at = None
            self._cell_again(time.time_ns())
        if now < self._again_at:
            return
        self._again_at = now + _AGAIN_SECONDS
        t = time.time_ns()
        if self._mode is not None:
            self.conv.mode.log(_json(mode_message(self._mode)), log_time=t)
        if self._rows:
            self.conv.robot_rows(self._rows, t, again=True)

    def _cell_again(self, t: int) -> None:
        """Geometry, boxes and each robot where it was last shown, for a viewer that just subscribed."""
        view = self.view
        view.statics(t)
        view.update_boxes(view.boxes, t, again=True)
        for robot, q in self._robot_q.items():
            view.sample(robot, max(t, view.robots[robot].last_tf), q)

    def _note(self, text: str, level: NoteLevel) -> None:
        if self.console is not None:
            with contextlib.suppress(Exception):
                self.console.note(text, level)


class _Subscriptions(ServerListener):
    """The SDK server's listener (called on its own thread): a subscription asks for the cell's state again."""

    def __init__(self, live: FoxgloveLive) -> None:
        self.live = live

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.live.subscribed()


def _json(value: dict[str, Any]) -> bytes:
    from orjson import dumps

    return dumps(value)


class _TeeConsole:
    """The console the live checker reports to: the run's console, and the Foxglove view."""

    def __init__(self, console: Console, live: FoxgloveLive) -> None:
        self.console = console
        self.live = live

    def note(self, text: str, level: NoteLevel = NoteLevel.INFO) -> None:
        self.console.note(text, level)
        self.live.finding_note(text, level)

    def set_mode(self, mode: str) -> None:
        set_mode = getattr(self.console, "set_mode", None)
        if set_mode is not None:
            set_mode(mode)
        self.live.set_mode(mode)

    def set_robots(self, rows: dict[str, Any]) -> None:
        self.live.set_robots(rows)

    def set_motion(self, rows: list[list[Any]]) -> None:
        self.live.set_motion(rows)

    def set_boxes(self, boxes: dict[str, list[Any]]) -> None:
        self.live.set_boxes(boxes)


class _Both(Tap):
    """The live checker (when on) and the Foxglove view as one tap: the proxy's taps list is built in one place
    (analyzer.taps.build_taps), which takes one checking tap. The view's hooks never raise."""

    def __init__(self, checker: Tap | None, live: FoxgloveLive) -> None:
        self.checker = checker
        self.live = live

    def start(self) -> None:
        start = getattr(self.checker, "start", None)
        if callable(start):
            start()

    def running(self, info: ProxyInfo) -> None:
        if self.checker is not None:
            self.checker.running(info)
        self.live.running(info)

    def chunk(self, record: ChunkRecord) -> None:
        if self.checker is not None:
            self.checker.chunk(record)
        self.live.chunk(record)

    def connection(self, event: ConnectionEvent) -> None:
        if self.checker is not None:
            self.checker.connection(event)
        self.live.connection(event)

    def gap(self, record: GapRecord) -> None:
        if self.checker is not None:
            self.checker.gap(record)
        self.live.gap(record)

    def done(self) -> None:
        try:
            if self.checker is not None:
                self.checker.done()
        finally:
            self.live.done()


def start_live(hostport: str, cell: Any = None) -> FoxgloveLive:
    """Serve on HOST:PORT (port 0: any free one), with the cell model's channels when given. ValueError with one
    line when it cannot."""
    from analyzer.proxy.addresses import parse_hostport

    host, port = parse_hostport(hostport)
    try:
        return FoxgloveLive(host, port, cell=cell)
    except Exception as e:  # the SDK's own error type, with the OS reason
        raise ValueError(f"--foxglove-ws: cannot serve on {hostport}: {e}") from None


def wrap_checker(live: FoxgloveLive, checker_factory: Callable[[Console], Tap] | None
                 ) -> Callable[[Console], Tap]:
    """The `live_checker` factory `record` passes to the proxy run: the checker (if any) on a tee console, and
    the Foxglove view, as one tap."""

    def build(console: Console) -> Tap:
        live.console = console
        checker = checker_factory(_TeeConsole(console, live)) if checker_factory is not None else None
        return _Both(checker, live)

    return build


__all__ = ["FoxgloveLive", "start_live", "wrap_checker"]
