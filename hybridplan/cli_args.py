"""The command line's arguments: the parser, its checked value types and its one-line errors.

:mod:`hybridplan.cli` runs the commands; this module says what they take.
Every value a flag takes is checked as it is parsed (a range error names the
flag), and argparse's own errors come out in the command's format, one line
``hybridplan: error: <flag>: <what>``, through :class:`Parser`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys
import warnings

from .checks import number, whole
from .exceptions import HybridPlanError, HybridPlanWarning
from .text import MAX_MESSAGE, encodable, excerpt, shown

__all__ = ["build_parser", "Parser", "checked", "scalar", "flag_name", "spec_flags", "cell_limit", "os_message",
           "parse_param_items", "gain_items",
           "show_warning", "MAX_WORKERS", "MAX_TRACK_SPEED"]

def flag_name(name: str) -> str:
    return "--" + name.rstrip("_").replace("_", "-")


def spec_flags() -> dict:
    """Every planner parameter as a command-line flag: name -> (the Param, the planners that take it)."""
    from .planners import PLANNERS

    flags = {}
    for spec in PLANNERS.values():
        for prm in spec.params:
            flags.setdefault(prm.name, (prm, []))[1].append(spec.name)
    return flags


def scalar(text: str, where: str):
    """A command-line value read as a YAML scalar (``1`` an int, ``1.0`` and ``1e3`` floats, true/false, null,
    text), or an error naming ``where``."""
    from .world.formats import load_yaml

    value = load_yaml(text, where, error=HybridPlanError)
    if isinstance(value, str) and not encodable(value):  # "\udce9": no notebook, table or journal can hold it
        raise HybridPlanError(f"{where}: {excerpt(value)} is not text UTF-8 can encode (a lone surrogate)")
    if isinstance(value, (list, dict)):
        raise HybridPlanError(f"{where}: {text!r} is not a YAML scalar (a number, true/false, null or text)")
    return value


def _yaml_value(text: str):
    """A flag's value read as a YAML scalar (numbers, true/false, null, text)."""
    try:
        return scalar(text, "value")
    except HybridPlanError as e:
        raise argparse.ArgumentTypeError(str(e).removeprefix("value: ")) from None


def _track_gain(text: str):
    """``NAME=V`` of ``--track-gain``: the name and the value read as a YAML scalar (the controller checks both)."""
    name, eq, value = text.partition("=")
    if not eq or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=V (a gain of the controller and its value), "
                                         f"got {excerpt(text)}")
    try:
        return name.strip(), scalar(value, "value")
    except HybridPlanError as e:
        raise argparse.ArgumentTypeError(str(e).removeprefix("value: ")) from None


def _workers(value, what: str) -> int:
    """``--workers``: a whole number of local processes this machine's memory holds (checked by the sweep's own
    :func:`~hybridplan.analysis.backends.check_workers`, imported only when the flag is given)."""
    from .analysis.backends import check_workers

    return check_workers(value, what)


def checked(check, **limits):
    """An argparse ``type``: the text as a YAML scalar, then ``check(value, "value", **limits)``
    (:func:`~hybridplan.checks.number` or :func:`~hybridplan.checks.whole`)."""
    def parse(text: str):
        try:
            return check(scalar(text, "value"), "value", **limits)
        except HybridPlanError as e:
            raise argparse.ArgumentTypeError(str(e).removeprefix("value: ").removeprefix("value ")) from None

    parse.__name__ = check.__name__
    return parse


#: Upper bounds of the command line's own numbers (documented in docs/guide.md).
MAX_WORKERS = 256
MAX_TRACK_SPEED = 100.0


class Parser(argparse.ArgumentParser):
    """argparse whose errors are the command's one line (``hybridplan: error: <flag>: <what>``), exit 2."""

    def error(self, message):
        m = re.fullmatch(r"argument ([^:]+): (.*)", message, flags=re.S)
        if m:
            flag = m.group(1).split("/")[-1]
            message = f"{flag}: {m.group(2)}"
        elif message.startswith("the following arguments are required: "):
            message = f"{message.split(': ', 1)[1]}: required"
        elif message.startswith("unrecognized arguments: "):
            message = f"{message.split(': ', 1)[1]}: not an option or argument of {self.prog}"
        raise HybridPlanError(" ".join(f"{message} (see {self.prog} --help)".split()))


def gain_items(pairs, flag: str = "--track-gain") -> dict:
    """The ``NAME=V`` pairs of ``--track-gain`` as a mapping; a gain given twice is an error (as ``--param``'s)."""
    out = {}
    for name, value in pairs or ():
        if name in out:
            raise HybridPlanError(f"{flag} {shown(name)}: given twice")
        out[name] = value
    return out


def parse_param_items(items) -> dict:
    """``NAME=VALUE`` pairs; values are read as YAML scalars (numbers, true/false, null, text)."""
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise HybridPlanError(f"--param {item}: give NAME=VALUE")
        if name.strip() in out:
            raise HybridPlanError(f"--param {name.strip()}: given twice")
        out[name.strip()] = scalar(value, f"--param {name.strip()}")
    return out


def build_parser() -> argparse.ArgumentParser:
    """The ``hybridplan`` parser: ``scen``, ``plan``, ``sweep``, ``reproduce`` and ``explore``, each with ``--max-cells``."""
    from .driving.controllers import CONTROLLERS, gains_text
    from .planners import planner_names
    from .world.grid import DEFAULT_MAX_CELLS, MAX_CELLS_LIMIT

    common = Parser(add_help=False)
    common.add_argument("--max-cells", type=checked(whole, low=1, high=MAX_CELLS_LIMIT), metavar="N",
                        help=f"the largest map read or built, in cells (default {DEFAULT_MAX_CELLS}, or "
                             f"$HYBRIDPLAN_MAX_CELLS)")
    p = Parser(prog="hybridplan", description="Grid and car-like path planning for mobile robots: scen, plan, drive, "
                                              "sweep, reproduce, explore, scenes.")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("scen", parents=[common], help="solve a MovingAI .map.scen file and check the optimal lengths")
    s.add_argument("file", help="the .map.scen file")
    s.add_argument("--map", help="the .map file (default: beside the .scen file)")
    s.add_argument("--every", type=checked(whole, low=1), default=1, metavar="K", help="solve every K-th row")
    s.add_argument("--method", choices=("astar", "jps", "auto"), default="astar",
                   help="A* (default), jump point search, or the faster of the two on this map; all exact")
    s.add_argument("--batch", action="store_true",
                   help="solve the rows in one compiled call (astar_many): faster, one time for all rows")
    s.add_argument("--json", action="store_true", help="print one JSON object")

    s = sub.add_parser("plan", parents=[common], help="plan on a scene YAML file")
    s.add_argument("scene", help="the scene .yaml file, or a shipped scene's name (hybridplan scenes)")
    s.add_argument("--planner", default="astar", choices=planner_names(), metavar="PLANNER",
                   help="one of: " + ", ".join(planner_names()) + " (default astar)")
    s.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="a planner parameter, e.g. --param k_rep=50 (repeatable); overrides the scene's planner: key")
    g = s.add_argument_group("planner parameters", "each applies only to the planners named; another planner "
                                                    "refuses it")
    for name, (prm, users) in spec_flags().items():
        kw = {"nargs": "?", "const": True} if prm.kind == "bool" else {}
        # no default: a flag left out is absent, so "--m-d null" (the classic repulsion) is not taken for it
        g.add_argument(flag_name(name), dest="param_" + name, type=_yaml_value, metavar="V", default=argparse.SUPPRESS,
                       help=f"{prm.describe()} ({', '.join(users)})", **kw)
    s.add_argument("--dilation", type=checked(number, low=0), metavar="R",
                   help="dilation radius in metres, >= 0 (default: the scene's)")
    s.add_argument("--smooth", choices=("polyline", "bezier", "bspline", "poly"),
                   help="smooth the path and report what the curve does")
    s.add_argument("--degree", type=checked(whole, low=1), metavar="K",
                   help="polynomial degree (poly: 1 to the path's points - 1) or B-spline order (bspline: 2 to the "
                        "path's points)")
    s.add_argument("--track", choices=CONTROLLERS,
                   help="follow the path (the smoothed curve with --smooth) with the scene's vehicle, forward and in "
                        "reverse, and report the run")
    s.add_argument("--track-gain", type=_track_gain, action="append", metavar="NAME=V",
                   help=f"a gain of the --track controller, repeatable; {gains_text()}")
    s.add_argument("--track-speed", type=checked(number, low=0, low_open=True, high=MAX_TRACK_SPEED),
                   metavar="V", help=f"tracking speed, m/s, in (0, {MAX_TRACK_SPEED:g}] (default 1)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--plot", metavar="FILE.png", help="save a figure of the scene and path (in the format of the "
                                                      "file's suffix; never over a file the run reads)")
    s.add_argument("--overwrite", action="store_true", help="let --plot replace an existing file")

    s = sub.add_parser("drive", parents=[common], help="the closed loop: plan, drive, replan where the car is")
    s.add_argument("scene", help="the scene .yaml file, or a shipped scene's name (appearing_obstacles: are sensed)")
    s.add_argument("--planner", default="hybrid-astar", choices=planner_names(), metavar="PLANNER",
                   help="the car planner (default hybrid-astar)")
    s.add_argument("--param", action="append", metavar="NAME=VALUE", help="a planner parameter (repeatable)")
    s.add_argument("--controller", default="regulated-pure-pursuit", choices=CONTROLLERS,
                   help="the tracker's controller (default regulated-pure-pursuit)")
    s.add_argument("--track-gain", type=_track_gain, action="append", metavar="NAME=V",
                   help=f"a gain of the controller, repeatable; {gains_text()}")
    s.add_argument("--speed", type=checked(number, low=0, low_open=True, high=MAX_TRACK_SPEED), default=1.0,
                   metavar="V", help=f"cruise speed, m/s, in (0, {MAX_TRACK_SPEED:g}] (default 1)")
    s.add_argument("--sensor-range", type=checked(number, low=0, high=1e4), default=8.0, metavar="M",
                   help="metres within which an appeared obstacle is seen (default 8)")
    s.add_argument("--max-deviation", type=checked(number, low=0, low_open=True, high=1e4), default=0.5,
                   metavar="M", help="metres off the plan that trigger a replan (default 0.5)")
    s.add_argument("--max-replans", type=checked(whole, low=1, high=1000), default=20, metavar="N",
                   help="plans at most, the first included (default 20)")
    s.add_argument("--max-time", type=checked(number, low=0, low_open=True, high=1e6), metavar="S",
                   help="seconds of driving at most (default: ten times the first plan's length at the speed, "
                        "and a minute)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--gif", metavar="FILE.gif", help="save an animation of the drive (never over an input)")
    s.add_argument("--overwrite", action="store_true", help="let --gif replace an existing file")

    s = sub.add_parser("sweep", parents=[common],
                       help="run a notebook (papermill) or a planner over a product of parameter values",
                       description="Sweep a notebook through papermill (NOTEBOOK), or a planner over scenes "
                                   "(--planner with --scenes and/or --random).  Resumable: run it again with "
                                   "the same --out and only the missing runs are computed.")
    s.add_argument("notebook", nargs="?", help="the notebook to sweep")
    s.add_argument("-p", nargs="+", action="append", metavar=("NAME", "VALUE"),
                   help="a parameter and its values (YAML scalars), repeatable: -p k_rep 50 100 -p rho0 5")
    s.add_argument("--planner", choices=planner_names(), metavar="PLANNER",
                   help="sweep this planner: " + ", ".join(planner_names()))
    s.add_argument("--scenes", nargs="+", metavar="FILE", help="scene .yaml files or shipped scenes' names")
    s.add_argument("--random", type=checked(whole, low=0), metavar="N",
                   help="add N random scenes of rectangles and circles")
    s.add_argument("--seed", type=checked(whole, low=0), default=0, help="seed of the random scenes (default 0)")
    s.add_argument("--size", type=checked(whole, low=2), nargs=2, metavar=("W", "H"),
                   help="random scenes' size in cells (100 50)")
    s.add_argument("--density", type=checked(number, low=0, high=0.7), help="random scenes' obstacle fraction, "
                                                                               "in [0, 0.7] (0.15)")
    s.add_argument("--resolution", type=checked(number, low=0, low_open=True),
                   help="random scenes' metres per cell (1.0)")
    s.add_argument("--robot-radius", type=checked(number, low=0), help="random scenes' robot radius (1.0)")
    s.add_argument("--out", metavar="DIR", help="folder for runs.jsonl, results.csv and executed notebooks "
                                                "(a notebook sweep's default: sweeps/<notebook name>)")
    s.add_argument("--format", choices=("csv", "parquet"), default="csv", help="results table format")
    s.add_argument("--workers", type=checked(_workers), metavar="N",
                   help=f"run on a local Dask cluster of N processes (1 to {MAX_WORKERS})")
    s.add_argument("--strict", action="store_true",
                   help="exit 1 when any run failed (default: only when every run failed)")
    s.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")

    s = sub.add_parser("reproduce", parents=[common], help="execute every notebook and write figures/REPRODUCTION.md")
    s.add_argument("notebooks", nargs="*", help="notebooks to run (default: all in notebooks/)")
    s.add_argument("--figures", help="figures folder (default: <repo>/figures)")
    s.add_argument("--output-dir", help="write executed notebooks here instead of in place")
    s.add_argument("--jobs", "-j", type=checked(whole, low=1, high=256),
                   help="notebooks run at once, each in its own kernel (default: one per core)")
    s.add_argument("--confirm", type=checked(whole, low=0), metavar="SEED",
                   help="confirmatory pass: re-run the notebooks that have a seed parameter with this new seed "
                        "(into a temporary folder), record in figures/confirmations.json whether each verdict held, "
                        "and rewrite figures/REPRODUCTION.md")

    s = sub.add_parser("explore", parents=[common],
                       help="start JupyterLab on the interactive explorer of a scene and print its URL")
    s.add_argument("scene", help="the scene .yaml file, or a shipped scene's name (hybridplan scenes)")
    s.add_argument("--planner", choices=planner_names(), metavar="PLANNER", help="the planner shown first")
    s.add_argument("--dir", default=".", help="folder of the notebook explore-<scene>.ipynb, and JupyterLab's "
                                              "root (default: here)")
    s.add_argument("--port", type=checked(whole, low=1, high=65535), help="local port (default: a free one)")
    s = sub.add_parser("scenes", parents=[common], help="list the scenes shipped with hybridplan")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def os_message(e: OSError) -> str:
    """``<file>: <what>`` for an error of the operating system (a folder we cannot create, a full disk, ...)."""
    where = e.filename if e.filename is not None else "file"
    return f"{where}: {e.strerror or e}"


@contextlib.contextmanager
def cell_limit(n):
    """``--max-cells``: the map-size limit for this command (and its workers), through its variable."""
    from .world.grid import MAX_CELLS_ENV

    old = os.environ.get(MAX_CELLS_ENV)
    if n is not None:
        os.environ[MAX_CELLS_ENV] = str(n)
    try:
        yield
    finally:
        if n is not None:
            if old is None:
                os.environ.pop(MAX_CELLS_ENV, None)
            else:
                os.environ[MAX_CELLS_ENV] = old


def show_warning(message, category, filename, lineno, file=None, line=None, _default=warnings.showwarning):
    """hybridplan's own warnings as one line each; others as Python prints them."""
    if issubclass(category, HybridPlanWarning):
        print(f"hybridplan: warning: {shown(message, MAX_MESSAGE)}", file=sys.stderr)
    else:
        _default(message, category, filename, lineno, file, line)
