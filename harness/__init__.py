"""Harness: single runs, studies, error norms, records and figures."""
__version__ = "0.1.0"
