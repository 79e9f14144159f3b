"""Tooling outside the runtime packages: studies, benches and cross-checks (run from the repository root:
``python -m tools.studies.NAME``); not installed."""
