"""rapidplan-analyzer: record, validate, replay and report RapidPlan 2.4 ASCII API traffic."""

from analyzer import native as _native

__version__ = "0.1.0"
API_VERSION = "2.4"

# Before any other module of the package is imported: RAPIDPLAN_PURE=1 keeps an installed compiled core from
# loading (analyzer/native.py).
_native.select()
