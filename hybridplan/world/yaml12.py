"""YAML as the guide (docs/guide.md) promises it: YAML 1.2's core schema, safe, no repeated keys, a bounded expansion of aliases.

PyYAML reads YAML 1.1: ``020`` is 16, ``1:05`` is 65, ``0b10100``, ``2_0`` and ``yes`` are numbers and truth
values, ``2001-12-14`` a date, and ``1e5`` text.  :func:`load_yaml` swaps PyYAML's implicit resolvers for YAML
1.2's core schema (null, true/false, decimal, ``0o`` and ``0x`` integers, floats with an exponent or a point,
``.inf`` and ``.nan``) and its constructors for ones that read those forms only, on libyaml's parser where
PyYAML has it.  Aliases are checked on the composed node graph: at most :data:`MAX_ALIASES`, none containing
itself, expanding to at most :data:`MAX_ALIAS_EXPANSION` more nodes than written (a "billion laughs" within the
alias limit made 140 MB of data from 438 bytes).
"""

from __future__ import annotations

import math
import re

from ..exceptions import MapError
from ..text import excerpt

__all__ = ["load_yaml", "MAX_ALIASES", "MAX_ALIAS_EXPANSION", "MAX_INT_DIGITS"]

#: Aliases (``*name``) a YAML file may use: enough to share a few lists, too few for a "billion laughs".
MAX_ALIASES = 100

#: How many nodes the aliases of a YAML document may add when expanded: a few shared lists, never a
#: "billion laughs" (64 aliases in 438 bytes made 140 MB of data).
MAX_ALIAS_EXPANSION = 100_000

# YAML 1.2's core schema, which the guide promises: 020 is 20, 0o17 octal, 0x1F hexadecimal; 1:05, 0b101,
# 2_0, yes and 2001-12-14 are text (PyYAML reads YAML 1.1: 16, 65, 5, 20, True and a date).
_CORE_RESOLVERS = (
    ("tag:yaml.org,2002:null", r"~|null|Null|NULL|", ["~", "n", "N", ""]),
    ("tag:yaml.org,2002:bool", r"true|True|TRUE|false|False|FALSE", list("tTfF")),
    ("tag:yaml.org,2002:int", r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", list("-+0123456789")),
    ("tag:yaml.org,2002:float", r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                                r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)", list("-+.0123456789")),
)
_YAML11_TAGS = {"tag:yaml.org,2002:" + t for t in ("null", "bool", "int", "float", "timestamp", "value", "merge")}


#: The most digits an integer in a YAML file (or a command-line value) may have: Python cannot write an int of
#: more than 4300 decimal digits, so a hexadecimal one of 5000 (read without that limit) broke every message
#: that quoted it.
MAX_INT_DIGITS = 1000


def _core_int(loader, node):
    text = loader.construct_scalar(node)
    if not re.fullmatch(_CORE_RESOLVERS[2][1], text):
        raise ValueError(f"{excerpt(text)} is not a YAML 1.2 integer")
    digits = len(text.lstrip("+-").removeprefix("0o").removeprefix("0x"))
    if digits > MAX_INT_DIGITS:
        raise ValueError(f"an integer of {digits} digits is more than the {MAX_INT_DIGITS} a number may have")
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)  # decimal, leading zeros and all: 020 is 20


def _core_float(loader, node):
    text = loader.construct_scalar(node)
    if not re.fullmatch(_CORE_RESOLVERS[3][1] + r"|[-+]?[0-9]+", text):
        raise ValueError(f"{excerpt(text)} is not a YAML 1.2 number")
    if text.lower().lstrip("+-") == ".inf":
        return -math.inf if text.startswith("-") else math.inf
    return math.nan if text.lower() == ".nan" else float(text)


def _core_bool(loader, node):
    text = loader.construct_scalar(node)
    if text.lower() not in ("true", "false"):
        raise ValueError(f"{excerpt(text)} is not a YAML 1.2 truth value (true or false)")
    return text.lower() == "true"


def _check_aliases(root) -> None:
    """A ``YAMLError`` if the document uses more than :data:`MAX_ALIASES` aliases, if an alias contains
    itself, or if expanding the aliases would add more than :data:`MAX_ALIAS_EXPANSION` nodes.

    Counted on the composed node graph, where an alias is a second reference to a node: the same for PyYAML's
    Python parser and libyaml's.
    """
    import yaml

    size, distinct, aliases, stack = {}, 0, 0, [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            kids = node.value if isinstance(node, yaml.SequenceNode) else \
                [n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode) else []
            size[key] = 1 + sum(size[id(k)] for k in kids)
            continue
        if key in size:
            if size[key] is None:
                raise yaml.YAMLError("an alias refers to a node that contains it")
            aliases += 1
            continue
        size[key] = None
        distinct += 1
        stack.append((node, True))
        if isinstance(node, yaml.SequenceNode):
            stack.extend((k, False) for k in reversed(node.value))
        elif isinstance(node, yaml.MappingNode):
            stack.extend((k, False) for pair in reversed(node.value) for k in reversed(pair))
    if aliases > MAX_ALIASES:
        raise yaml.YAMLError(f"more than {MAX_ALIASES} aliases")
    extra = size[id(root)] - distinct
    if extra > MAX_ALIAS_EXPANSION:
        raise yaml.YAMLError(f"its aliases expand to {extra} more nodes than written, more than the "
                             f"{MAX_ALIAS_EXPANSION} allowed")


def _yaml_loader():
    import yaml

    # libyaml's parser where PyYAML has it (four times faster); the checks below work on what either composes
    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
        """Safe YAML 1.2 (core schema), no repeated keys, few aliases and a bounded expansion of them."""

        def get_single_node(self):
            node = super().get_single_node()
            if node is not None:
                _check_aliases(node)
            return node

        def construct_mapping(self, node, deep=False):
            if isinstance(node, yaml.MappingNode):
                seen = set()
                for key_node, _ in node.value:
                    key = self.construct_object(key_node, deep=True)
                    if isinstance(key, (str, int, float, bool)) or key is None:
                        if key in seen:
                            raise yaml.YAMLError(f"key {excerpt(key)} is given twice "
                                                 f"(line {key_node.start_mark.line + 1})")
                        seen.add(key)
            return super().construct_mapping(node, deep=deep)

    # the 1.1 resolvers out, the 1.2 core schema's in (int before float: "20" matches both)
    Loader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag not in _YAML11_TAGS]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    for tag, rx, first in _CORE_RESOLVERS:
        Loader.add_implicit_resolver(tag, re.compile(f"^(?:{rx})$"), first)
    for tag, fn in (("int", _core_int), ("float", _core_float), ("bool", _core_bool)):
        Loader.add_constructor("tag:yaml.org,2002:" + tag, fn)
    Loader.add_constructor("tag:yaml.org,2002:timestamp", yaml.SafeLoader.construct_yaml_str)
    return Loader


_LOADER = None


def load_yaml(text: str, where: str, *, error=MapError):
    """The data of a YAML document (see the module docstring), or ``error`` naming ``where``.

    Examples
    --------
    >>> from hybridplan.world.formats import load_yaml
    >>> load_yaml("k_rep: 1e3\\nstart: [1, 2]", "scene")
    {'k_rep': 1000.0, 'start': [1, 2]}
    >>> load_yaml("a: 1\\na: 2", "scene")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.MapError: scene: invalid YAML: key 'a' is given twice (line 2)
    """
    import yaml

    global _LOADER
    if _LOADER is None:
        _LOADER = _yaml_loader()
    try:
        return yaml.load(text, Loader=_LOADER)  # noqa: S506 (a SafeLoader subclass)
    except yaml.MarkedYAMLError as e:  # the problem and where, without PyYAML's quoted context
        mark = e.problem_mark or e.context_mark
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise error(f"{where}: invalid YAML: {e.problem or e.context}{at}") from None
    except yaml.YAMLError as e:
        raise error(f"{where}: invalid YAML: {' '.join(str(e).split())}") from None
    except (ValueError, TypeError, RecursionError) as e:  # a scalar YAML's constructors cannot build
        raise error(f"{where}: invalid YAML: {e}") from None
