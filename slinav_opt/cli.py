"""The ``slinav-opt`` command.

Exit status: 0 success, 1 a run that failed (e.g. an estimator that did not
converge), 2 bad input (config, kernels, observation files): always one clear
line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .config import ConfigError


class InputError(ValueError):
    """Bad user input detected outside the config loader (one-line message)."""


def _cmd_env(args) -> int:
    from . import ephemeris, report
    from .config import load_problem

    problem = load_problem(args.problem)
    et0 = ephemeris.et_from_utc(problem.arc.start_utc)
    et1 = ephemeris.et_from_utc(problem.arc.end_utc)
    eph = ephemeris.build_arc_ephemeris(problem, et0, et1)
    summary = ephemeris.geometry_summary(problem, eph)
    print(report.format_env_table(summary))
    out = Path(args.out)
    report.write_json(out / "summary.json", summary)
    print(f"wrote {out / 'summary.json'}")
    return 0


def _commands():
    """Subcommands registered by the modules that implement them: name -> (help, add_arguments, run)."""
    cmds = {
        "env": ("arc geometry: distances, Sun-Earth-probe angle, station visibility", _args_problem_out, _cmd_env),
    }
    try:
        from . import commands
    except ImportError:  # pragma: no cover - commands arrive with later modules
        return cmds
    cmds.update(commands.COMMANDS)
    return cmds


def _args_problem_out(p: argparse.ArgumentParser) -> None:
    p.add_argument("problem", help="problem file, e.g. problems/orex_orbit_a.yaml")
    p.add_argument("--out", default="out/env", help="output folder (default: out/env)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="slinav-opt",
        description="Orbit determination with onboard accelerometers: batch (IPOPT) and Kalman estimators at Bennu.",
    )
    parser.add_argument("--version", action="version", version=f"slinav-opt {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback of a failure")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (help_text, add_args, run) in _commands().items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        add_args(p)
        p.set_defaults(func=run)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    from .ephemeris import EphemerisError
    from .scenario import DataError
    from .tdm import TdmError
    from .truth import TruthError

    try:
        return int(args.func(args) or 0)
    except (ConfigError, InputError, EphemerisError, TdmError, DataError) as exc:
        if args.debug:
            raise
        print(f"slinav-opt: error: {exc}", file=sys.stderr)
        return 2
    except TruthError as exc:
        if args.debug:
            raise
        print(f"slinav-opt: failed: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 0
    except KeyboardInterrupt:
        print("slinav-opt: interrupted; finished files are complete, nothing half-written was kept", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
