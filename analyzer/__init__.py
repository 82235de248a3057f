"""rapidplan-analyzer: record, validate, replay and report RapidPlan 2.4 ASCII API traffic."""

from analyzer import native as _native

__version__ = "0.1.0"
API_VERSION = "2.4"

# Before any other module of the package is imported: load the compiled core only when it is complete and
# newer than its sources (analyzer/native.py).
_native.select()
