"""A rules overlay: what one site's controller was seen to do, applied over `rules/rapidplan-2.4.yaml`.

How this works: `spec-diff --write-overlay` turns the disagreements of a capture into `facts`, each addressing a
topic and (optionally) an argument key, with what the controller did: it knew the topic or key (`known`),
accepted values our rules reject (`accepted`), accepted a value outside our range (`range`), or did without an
argument we call required (`required: false`). `apply_overlay` edits the raw rules tree before it is built into
an `ApiSpec`, so there is still one loader and one validator; every fact it touches gets confidence
`observed` (or what the overlay says) and the overlay's source. The format is in docs/rules.md.
"""

from __future__ import annotations

import copy
from typing import Any

OVERLAY_FORMAT = 1
_FACT_KEYS = frozenset({"topic", "key", "known", "accepted", "range", "required", "confidence", "source", "note"})
_CONFIDENCES = ("observed", "documented", "inferred", "assumed")


class OverlayError(ValueError):
    """A malformed overlay; the message is one line naming the file and the fact."""


def _fail(name: str, where: str, message: str) -> OverlayError:
    return OverlayError(f"{name}: {where}: {message}")


def check_overlay(raw: object, name: str) -> list[dict[str, Any]]:
    """The overlay's facts, validated; raises OverlayError naming the file and the fact."""
    if not isinstance(raw, dict):
        raise _fail(name, "(top)", "expected a mapping with rapidplan_rules_overlay and facts")
    version = raw.get("rapidplan_rules_overlay")
    if version != OVERLAY_FORMAT:
        raise _fail(name, "rapidplan_rules_overlay", f"expected {OVERLAY_FORMAT}, got {version!r}")
    facts = raw.get("facts") or []
    if not isinstance(facts, list):
        raise _fail(name, "facts", "expected a list")
    out: list[dict[str, Any]] = []
    for i, f in enumerate(facts):
        where = f"facts[{i}]"
        if not isinstance(f, dict):
            raise _fail(name, where, "expected a mapping")
        unknown = sorted(set(map(str, f)) - _FACT_KEYS)
        if unknown:
            raise _fail(name, f"{where}.{unknown[0]}", f"not an overlay field ({', '.join(sorted(_FACT_KEYS))})")
        topic = f.get("topic")
        if not isinstance(topic, str) or not topic:
            raise _fail(name, f"{where}.topic", "missing")
        key = f.get("key")
        if key is not None and (not isinstance(key, str) or not key):
            raise _fail(name, f"{where}.key", "expected an argument key")
        if "accepted" in f and not isinstance(f["accepted"], list):
            raise _fail(name, f"{where}.accepted", "expected a list of values")
        if "range" in f:
            rv = f["range"]
            if not (isinstance(rv, list) and len(rv) == 2 and all(
                    x is None or (isinstance(x, (int, float)) and not isinstance(x, bool)) for x in rv)):
                raise _fail(name, f"{where}.range", "expected [min, max] (numbers or null)")
        if "required" in f and f["required"] is not False:
            raise _fail(name, f"{where}.required", "only 'required: false' can be observed")
        if str(f.get("confidence", "observed")) not in _CONFIDENCES:
            raise _fail(name, f"{where}.confidence", f"expected one of {', '.join(_CONFIDENCES)}")
        if key is None and any(k in f for k in ("accepted", "range", "required")):
            raise _fail(name, where, "accepted, range and required need a key")
        out.append(f)
    return out


def apply_overlay(api_raw: object, overlay_raw: object, name: str) -> object:
    """A copy of the raw rules tree with the overlay's facts applied (the input is left untouched)."""
    facts = check_overlay(overlay_raw, name)
    if not isinstance(api_raw, dict) or not isinstance(api_raw.get("commands"), dict):
        return api_raw  # the spec loader reports what is wrong with the rules file itself
    tree = copy.deepcopy(api_raw)
    commands: dict[str, Any] = tree["commands"]
    by_lower = {str(k).lower(): str(k) for k in commands}
    for i, f in enumerate(facts):
        conf = str(f.get("confidence", "observed"))
        source = str(f.get("source") or name)
        topic = by_lower.get(f["topic"].lower())
        if topic is None:
            topic = f["topic"]
            commands[topic] = {
                "section": "", "group": "overlay", "args": [],
                "args_complete": {"value": False, "confidence": conf, "source": source},
                "deprecated": {"value": False, "confidence": conf},
                "notes": f"known to this site's controller ({source})",
            }
            by_lower[topic.lower()] = topic
        cmd = commands[topic]
        if not isinstance(cmd, dict):
            raise _fail(name, f"facts[{i}].topic", f"rules entry of {topic} is not a mapping")
        key = f.get("key")
        if key is None:
            if f.get("known"):
                cmd.pop("only_in", None)  # a 2.0 topic this 2.4 controller still answers
            continue
        args = cmd.setdefault("args", [])
        row = next((a for a in args if isinstance(a, dict) and a.get("key") == key), None)
        if row is None:
            row = {"key": key, "type": "any", "required": False, "confidence": conf, "source": source,
                   "note": "an argument this site's controller knows"}
            args.append(row)
        if "accepted" in f:
            row["accepted"] = [*(row.get("accepted") or []), *f["accepted"]]
            row["accepted_source"] = source
        if "range" in f:
            row["range"] = list(f["range"])
            row["range_confidence"] = conf
            row["source"] = f"{row.get('source', '')}; range: {source}".lstrip("; ")
        if f.get("required") is False:
            row["required"] = False
            row["required_confidence"] = conf
    return tree
