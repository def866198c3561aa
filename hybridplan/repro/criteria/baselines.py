"""Criteria of the baselines RRT and D*, and the planners' clearance (paper 000, section 4): T000-F7, F8, F9."""

from __future__ import annotations
