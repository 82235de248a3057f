"""Foxglove: a capture as Foxglove's well-known messages (offline export), and the same channels live from the proxy.

How this works: `topics` turns the core's values (capture records, findings, the RP3xx tracker's mode and robot
state) into `foxglove.messages` values on named topics, one place for both uses; `scene` turns the cell
(pinocchio model, coal geometry, obstacles) and the kinematic replay's traced moves into frame transforms,
joint states and scene entities in metres; `export` writes a derived MCAP with the official foxglove-sdk writer;
`live` is the proxy tap that serves the same channels over the SDK's WebSocket server. Depends on the core
(capture, checks, cell, motion); nothing in the core imports it. See docs/foxglove.md.
"""

from __future__ import annotations
