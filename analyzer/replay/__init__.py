"""Traffic replay and diff: re-send a recorded session, record the answers, compare two runs.

Sans-IO: `pairing` (requests and their replies, as the checker pairs them), `plan` (what to send and wait for; the safety gate), `diff`.
The asyncio edge is `driver`; `source` loads captures through `analyzer.capture`. See docs/replay.md.
"""
