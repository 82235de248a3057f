"""Fault profiles: deliberate controller misbehaviour, so the checkers have something to find.

Each profile names the traffic it produces (docs/simulator.md); several combine (`--fault wrong-id,slow`).
"""

from __future__ import annotations

from enum import Enum


class Fault(Enum):
    DROP_DELAYED = "drop-delayed"
    WRONG_ID = "wrong-id"
    DUPLICATE_SEQ = "duplicate-seq"
    YAML_IN_CSV_MODE = "yaml-in-csv-mode"
    ACCEPT_IN_WRONG_MODE = "accept-in-wrong-mode"
    TCP_OFFSET = "tcp-offset"
    SLOW = "slow"
    RESET_MID_MOVE = "reset-mid-move"


FAULT_HELP: dict[Fault, str] = {
    Fault.DROP_DELAYED: "never sends a DelayedResponse (Feedback still flows): missing-delayed-response",
    Fault.WRONG_ID: "YAML replies echo a different id (request id + 1000, or id + '_x'): response-id-mismatch",
    Fault.DUPLICATE_SEQ: "every second seq-carrying command reuses the previous seq: duplicate-seq",
    Fault.YAML_IN_CSV_MODE: "answers in YAML although CSV was selected: wrong-response-format",
    Fault.ACCEPT_IN_WRONG_MODE: "answers code 0 (and a code-0 DelayedResponse) to commands its mode must refuse,"
                                " without acting on them: accepted-in-wrong-mode",
    Fault.TCP_OFFSET: "GetTCPPose is off by +5 mm in x (base frame): tcp-pose-mismatch",
    Fault.SLOW: "every Response is sent 500 ms / speedup late: slow-response",
    Fault.RESET_MID_MOVE: "resets (TCP RST) the connection halfway through each connection's first move:"
                          " connection-reset, missing-delayed-response",
}

TCP_OFFSET_MM = (5.0, 0.0, 0.0)
SLOW_RESPONSE_S = 0.5


class FaultError(ValueError):
    pass


def parse_faults(text: str | None) -> frozenset[Fault]:
    """`drop-delayed,slow` -> {Fault.DROP_DELAYED, Fault.SLOW}; raises FaultError naming the unknown one."""
    if not text:
        return frozenset()
    out = set()
    for part in text.split(","):
        name = part.strip().lower()
        if not name:
            continue
        try:
            out.add(Fault(name))
        except ValueError:
            known = ", ".join(f.value for f in Fault)
            raise FaultError(f"unknown fault profile {name!r} (known: {known})") from None
    return frozenset(out)
