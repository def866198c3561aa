"""Criteria of curve fitting of planned paths (paper 000, section 3.4; paper 004): T000-F13, T004-F1."""

from __future__ import annotations
