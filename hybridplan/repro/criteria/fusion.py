"""Criteria of the A*-APF fusion (paper 001, section 3): T001-E12, F7, F9."""

from __future__ import annotations
