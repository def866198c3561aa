"""Criteria of paper 003's 2 m world: T003-F1, F3, T1."""

from __future__ import annotations
