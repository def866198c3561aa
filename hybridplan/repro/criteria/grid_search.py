"""Criteria of A*'s directions and heuristics (paper 001, section 2.1): T001-F2, E2."""

from __future__ import annotations
