"""Study reports built from a study's records: tables and figures, handed to report.py to write."""

from __future__ import annotations


def table6(out, study, specs, records, cells) -> dict:
    return {}
