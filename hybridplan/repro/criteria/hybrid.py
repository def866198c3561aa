"""Criteria of the IAPF to IA* hybrid and the comparison tables (paper 000, section 3.3 and Table 1; paper 001, Fig. 10): T000-F12, T1; T001-F10."""

from __future__ import annotations
