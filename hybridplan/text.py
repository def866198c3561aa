"""User text as it may be shown: control characters escaped, unencodable characters escaped, length bounded.

Every string that reaches a terminal or a message from outside the program (a scene's ``name:``, a file name, a
value from a file) goes through :func:`shown` (text) or :func:`excerpt` (a bounded ``repr`` of any value), so
a terminal escape sequence in a file cannot drive the terminal, a lone surrogate or a file name that is not
UTF-8 cannot crash the print, and a value of a hundred megabytes is quoted in a few dozen characters.

Examples
--------
>>> from hybridplan.text import excerpt, shown
>>> shown("room\\x1b[2J 1")
'room\\\\x1b[2J 1'
>>> shown("bad\\udcff name")
'bad\\\\udcff name'
>>> excerpt("x" * 1000, 20)
"'xxxxxxx...xxxxxxxx'"
>>> excerpt([1, 2, 3])
'[1, 2, 3]'
>>> excerpt(16 ** 5000)
'<a whole number of about 6021 digits>'
"""

from __future__ import annotations

import json
import math
import reprlib
import unicodedata

__all__ = ["shown", "excerpt", "encodable", "label_text", "strict_json", "finite_or_none", "MAX_MESSAGE"]

#: The longest error line printed, in characters (the rest is cut with "...").
MAX_MESSAGE = 2000


def _escape_char(ch: str) -> str:
    code = ord(ch)
    if code < 0x100:
        return f"\\x{code:02x}"
    if code < 0x10000:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def _unsafe(ch: str) -> bool:
    # C0 and C1 controls, DEL, surrogates, and the format characters that reorder text (bidi overrides)
    return unicodedata.category(ch) in ("Cc", "Cs", "Cf") and ch not in "\u200d"


def shown(text, limit: int | None = None) -> str:
    """``str(text)`` with every control, surrogate and text-reordering character written as an escape
    (``\\x1b``, ``\\udcff``, ``\\u202e``); cut to ``limit`` characters with ``...`` in the middle."""
    s = str(text)
    if not s.isprintable() or any(_unsafe(ch) for ch in s if not ch.isascii()):
        s = "".join(_escape_char(ch) if _unsafe(ch) else ch for ch in s)
    if limit is not None and len(s) > limit:
        half = max(1, (limit - 3) // 2)
        s = s[:half] + "..." + s[-half:]
    return s


class _Repr(reprlib.Repr):
    """:class:`reprlib.Repr` that can quote any int: one past Python's limit for writing ints in decimal
    (4300 digits, ``sys.get_int_max_str_digits``) raised a ``ValueError`` from inside the quoting."""

    def repr_int(self, x, level):
        try:
            return super().repr_int(x, level)
        except ValueError:  # too many digits to write: say how many
            digits = int(x.bit_length() * 0.30102999566398120) + 1
            return f"{'-' if x < 0 else ''}<a whole number of about {digits} digits>"


def excerpt(value, limit: int = 60) -> str:
    """A bounded, escaped ``repr`` of ``value`` for a message: a long string, a deep or long list is cut
    (:mod:`reprlib`), so quoting a value never costs more than its first few items; an int of thousands of
    digits is its size in words."""
    r = _Repr()
    r.maxstring = r.maxother = r.maxlong = max(12, limit)
    r.maxlist = r.maxtuple = r.maxdict = r.maxset = r.maxfrozenset = r.maxdeque = r.maxarray = 8
    r.maxlevel = 3
    return shown(r.repr(value), limit=max(limit, 12) * 2)


def encodable(text: str) -> bool:
    """Whether UTF-8 can encode ``text`` (it has no lone surrogate).

    >>> encodable("ok"), encodable("\\ud800")
    (True, False)
    """
    try:
        str(text).encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def label_text(text) -> str:
    """A label for a table or a journal (a scene's name, a file's stem): text every format can hold, control
    characters, lone surrogates and the bytes of a file name that is not UTF-8 written as escapes.

    >>> label_text("caf\\udce9")
    'caf\\\\udce9'
    """
    return shown(text)


def finite_or_none(obj):
    """``obj`` with every NaN and infinity (also in lists and mappings, and numpy scalars) as ``None``."""
    if isinstance(obj, float) or (hasattr(obj, "dtype") and getattr(obj, "ndim", 1) == 0
                                  and obj.dtype.kind == "f"):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_none(v) for v in obj]
    return obj


def strict_json(obj, **kw) -> str:
    """``json.dumps`` that never writes ``NaN`` or ``Infinity`` (they become ``null``): strict JSON.

    >>> strict_json({"length": float("nan"), "ok": [1.5, float("inf")]})
    '{"length": null, "ok": [1.5, null]}'
    """
    return json.dumps(finite_or_none(obj), allow_nan=False, default=_plain, **kw)


def _plain(v):
    """numpy scalars as Python numbers; anything else JSON cannot hold as its text."""
    if hasattr(v, "item"):
        return finite_or_none(v.item())
    return str(v)
