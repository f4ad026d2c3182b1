"""Helpers for tests and benchmarks (importable by spawned worker processes, unlike tests/)."""
