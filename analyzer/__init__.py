"""rapidplan-analyzer: record, validate, replay and report RapidPlan 2.4 ASCII API traffic."""

__version__ = "0.1.0"
API_VERSION = "2.4"
