"""The rules/ YAML files parsed once per content: every later start reads the parsed documents back in a few ms.

Even libyaml's C loader builds the Python objects in Python: rules/ takes 0.1-0.5 s, most of a short `check`'s
own time, and a CI step checking hundreds of captures pays it each time. The parsed documents (plain dicts,
lists, strings and numbers) are kept with `marshal`, which cannot run code when read back, in the user's cache
directory under a key made of the file's bytes, the PyYAML version and the interpreter: an edited file, another
PyYAML or another Python simply misses. Any trouble with the cache (unwritable, damaged, a value marshal cannot
hold) falls back to parsing; parse errors are the loader's own, exactly as without the cache.

`RAPIDPLAN_CACHE_DIR` moves the cache; set to an empty value, it turns it off.
"""

from __future__ import annotations

import hashlib
import marshal
import os
import sys
import time
from pathlib import Path

import yaml

CACHE_ENV = "RAPIDPLAN_CACHE_DIR"


def cache_dir() -> Path | None:
    """Where parsed rules are kept: RAPIDPLAN_CACHE_DIR, else the platform's per-user cache directory."""
    chosen = os.environ.get(CACHE_ENV)
    if chosen is not None:
        return Path(chosen) if chosen else None
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
        return base / "rapidplan-analyzer" / "Cache"
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / "rapidplan-analyzer"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rapidplan-analyzer"


def load_yaml(path: Path) -> object:
    """The YAML document in `path` (safe loader). OSError and yaml.YAMLError propagate as from yaml itself."""
    data = path.read_bytes()
    where = cache_dir()
    cached = None
    if where is not None:
        key = hashlib.sha256(b"%s\0%s\0%s" % (yaml.__version__.encode(), sys.implementation.cache_tag.encode(),
                                                data)).hexdigest()[:32]
        cached = where / f"{path.stem}-{key}.marshal"
        try:
            return marshal.loads(cached.read_bytes())
        except (OSError, ValueError, EOFError, TypeError):
            pass
    # libyaml's C loader when PyYAML has it (about 8x the pure one), the pure loader otherwise
    doc = yaml.load(data, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    if cached is not None:
        try:
            cached.parent.mkdir(parents=True, exist_ok=True)
            tmp = cached.with_name(f"{cached.name}.{os.getpid()}.tmp")
            tmp.write_bytes(marshal.dumps(doc))
            os.replace(tmp, cached)  # whole or not at all, even with several processes starting at once
            _prune(cached)
        except (OSError, ValueError):
            pass
    return doc


def _prune(kept: Path, max_age_s: float = 7 * 86400) -> None:
    """On a miss only: drop this file's other entries older than a week (each edit of rules/ adds one)."""
    now = time.time()
    for old in kept.parent.glob(f"{kept.stem.rsplit('-', 1)[0]}-*.marshal"):
        if old != kept and now - old.stat().st_mtime > max_age_s:
            old.unlink(missing_ok=True)
