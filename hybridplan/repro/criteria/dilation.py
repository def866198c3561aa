"""Criteria of obstacle dilation (paper 000, section 2.1): T000-F1."""

from __future__ import annotations
