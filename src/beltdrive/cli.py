"""Command-line interface: ``beltdrive run``, ``report``, ``plot``, ``animate``, ``export``, ``analytic``,
``sweep``, ``reproduce``.

Exit status: 0 success, 1 the simulation failed (results so far are written, with the failure
in summary.json and the state in failure_state.npz), 2 invalid input (also a refused
``--resume``), 3 no steady state exists (analytic: gross slip), 130 the run was interrupted by
SIGINT (Ctrl-C), 143 by SIGTERM (results so far and a checkpoint are written).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="beltdrive",
        description="Belt-drive dynamics: ANCF belt, rigid pulleys, LCP contact with Coulomb friction.",
    )
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    run = sub.add_parser(
        "run",
        help="simulate a drive file and write results.nc and summary.json",
        description="Simulate the drive described by DRIVE (TOML) and write DIR/results.nc "
        "(NetCDF time series) and DIR/summary.json (means over the averaging window).",
    )
    run.add_argument("drive", metavar="DRIVE", help="drive file (TOML)")
    run.add_argument("--out", metavar="DIR", default=None,
                     help="output folder (default: out/<drive name>)")
    run.add_argument("--t-end", type=float, default=None, metavar="S",
                     help="end time [s] overriding solver.t_end_s (e.g. for a short trial run)")
    run.add_argument("--force", action="store_true",
                     help="replace the results already in DIR (they are kept until the new ones are written; "
                     "the figures and CSV files made from them are removed then)")
    run.add_argument("--resume", action="store_true",
                     help="continue the run in DIR from its last checkpoint (DIR/checkpoint.npz), appending to "
                     "DIR/results.nc; the drive file and --t-end must be those the run was started with")
    run.add_argument("--no-progress", action="store_true", help="do not show the progress bar")
    run.add_argument("--engine", choices=("compiled",), default="compiled",
                     help="the engine: compiled (Numba; the first run on a machine compiles it, about three "
                     "minutes, cached afterwards), the only one; kept for compatibility")
    rep = sub.add_parser(
        "report",
        help="steady-state checks of a finished run (torques, span tensions, creep, stick/slip zones)",
        description="Read DIR/results.nc and DIR/summary.json of a finished run and print the "
        "verification numbers over the averaging window: driver torque, span tensions and their "
        "difference against load/R, speed loss against the creep kinematics with the run's own "
        "span tensions, stick and slip zones on every pulley, the stick-zone friction scatter of "
        "every pulley (standard deviation of the friction of the sticking points from 30 deg of "
        "wrap to where fewer than 90 percent of the samples stick, and its ratio to their mean normal "
        "force), penetration and LCP counters.",
    )
    rep.add_argument("dir", metavar="DIR", help="output folder of `beltdrive run`")
    rep.add_argument("--drive", metavar="DRIVE", default=None,
                     help="drive file (default: the drive stored in results.nc)")
    rep.add_argument("--json", metavar="FILE", default=None, help="also write the numbers as JSON")
    from .views import add_parsers as _add_view_parsers

    _add_view_parsers(sub)
    try:
        from . import analytic

        analytic.add_parser(sub)
    except ImportError:  # pragma: no cover
        pass
    from . import reproduce, sweep

    sweep.add_parser(sub)
    reproduce.add_parser(sub)
    return p


def _run(args: argparse.Namespace) -> int:
    from .analytic import AnalyticError
    from .geometry import GeometryError
    from .model import DriveFileError, load_drive, simulator_unsupported
    from .checkpoint import ResumeError, check_resumable
    from .outdir import OutputDirError, prepare_out_dir
    from .preflight import run_warnings
    from .simulation import simulate

    try:
        drive = load_drive(args.drive)
        unsupported = simulator_unsupported(drive)
        if unsupported:
            raise DriveFileError("\n".join(unsupported))
        if args.t_end is not None:  # the checks solver.t_end_s has in the file (model.Solver)
            sv = drive.solver
            if args.t_end <= 0:
                raise DriveFileError("--t-end: must be positive")
            if args.t_end < sv.step_s:
                raise DriveFileError(f"--t-end: must not be smaller than solver.step_s ({sv.step_s:g} s)")
            if sv.output_interval_s is not None and args.t_end < sv.output_interval_s:
                raise DriveFileError(f"--t-end: must not be smaller than solver.output_interval_s "
                                     f"({sv.output_interval_s:g} s)")
        system = _compile(drive, args.engine)
    except DriveFileError as exc:
        print(f"error: {args.drive}:\n  " + str(exc).replace("\n", "\n  "), file=sys.stderr)
        return 2
    except GeometryError as exc:
        field = "belt.route" if drive.belt.route is not None else "pulleys"
        print(f"error: {args.drive}:\n  {field}: {exc}", file=sys.stderr)
        return 2
    except AnalyticError as exc:  # the rest state of belt and tensioner arm (its message names the field)
        print(f"error: {args.drive}:\n  {exc}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("out") / drive.name
    if args.resume and args.force:
        print("error: --resume and --force exclude each other (--resume continues the run in DIR, --force "
              "replaces it)", file=sys.stderr)
        return 2
    t_end = args.t_end if args.t_end is not None else None
    try:  # before the run (and before the kernels load): the folder is writable, its results safe
        prepare_out_dir(out, force=args.force, resume=args.resume)
        if args.resume:
            check_resumable(out, drive, drive.solver.t_end_s if t_end is None else t_end)
    except (OutputDirError, ResumeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for line in run_warnings(drive):  # before the run's time is spent (beltdrive.preflight)
        print(f"warning: {line}", file=sys.stderr)
    try:
        outcome = simulate(drive, out_dir=out, progress=not args.no_progress, system=system, t_end=t_end,
                           resume=args.resume)
    except ResumeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # before the integration (kernels compiling) or a second Ctrl-C
        print(f"error: interrupted before the run could stop cleanly; see {out}", file=sys.stderr)
        return 130
    s = outcome.summary
    perf = s["performance"]
    kern = f", kernels compiled in {perf['compile_time_s']:.1f} s" if perf.get("kernels_compiled") else ""
    print(f"{drive.name}: {outcome.integration.message}; {perf['steps']} steps in "
          f"{perf['wall_time_s']:.1f} s ({perf['engine']} engine{kern}); "
          f"results in {out}/results.nc, {out}/summary.json")
    if not outcome.success:
        print(f"error: {outcome.integration.message}", file=sys.stderr)
        if "failure" in s:
            print(f"  the state it stopped in is in {out}/{s['failure']['state_file']}; the failure in "
                  f"{out}/summary.json (\"failure\")", file=sys.stderr)
        if s["status"] == "interrupted":
            print(f"  continue it with: beltdrive run {args.drive} --out {out} --resume"
                  + (f" --t-end {args.t_end:g}" if args.t_end is not None else ""), file=sys.stderr)
            return 143 if "SIGTERM" in outcome.integration.message else 130
        return 1
    return 0


def _compile(drive, engine: str):
    """The compiled drive (``engine`` is "compiled", the only engine)."""
    from .engine.build import build

    return build(drive)


def _report(args: argparse.Namespace) -> int:
    from .model import DriveFileError
    from .report import format_report, steady_report

    d = Path(args.dir)
    if not (d / "results.nc").is_file() or not (d / "summary.json").is_file():
        print(f"error: {d}: no results.nc and summary.json (run `beltdrive run` first)", file=sys.stderr)
        return 2
    try:
        summ = json.loads((d / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        print(f"error: {d}/summary.json: cannot be read ({exc})", file=sys.stderr)
        return 2
    if summ.get("status") == "running":
        print(f"error: {d}: the run has not finished (summary.json status 'running': it is still running, or it "
              f"was killed; {_how_to_go_on(d, summ)})", file=sys.stderr)
        return 2
    if summ.get("complete") is False:
        t_stop, window = summ.get("t_end_s"), summ.get("window_s")
        if t_stop is None or window is None or t_stop < window[0]:
            print(f"error: {d}: the run is incomplete (status {summ.get('status')!r}) and stopped before its "
                  f"averaging window {window} s: nothing to report ({_how_to_go_on(d, summ)})", file=sys.stderr)
            return 2
        print(f"note: {d}: the run is incomplete (status {summ.get('status')!r}, stopped at t = {t_stop:.6g} s); "
              "the report covers the samples of the window up to there", file=sys.stderr)
    try:
        rep = steady_report(d, args.drive)
    except (DriveFileError, KeyError) as exc:
        print(f"error: {d}: {exc}", file=sys.stderr)
        return 2
    print(format_report(rep))
    if args.json:
        Path(args.json).write_text(json.dumps(rep, indent=2) + "\n")
    return 0


def _how_to_go_on(d: Path, summ: dict) -> str:
    """What to do with the incomplete run in ``d`` (its ``summary.json`` ``summ``): resume it
    where a checkpoint is left, else run it again; a failed run after mending what its
    ``failure`` block names."""
    from .checkpoint import CHECKPOINT

    if (d / CHECKPOINT).is_file():
        return "resume it with beltdrive run ... --resume"
    if summ.get("status") == "failed":
        advice = (summ.get("failure") or {}).get("advice")
        return ("it failed and leaves no checkpoint; " + (f"{advice}; " if advice else "")
                + "then run it again with beltdrive run ... --force")
    return "it leaves no checkpoint to resume from: run it again with beltdrive run ... --force"


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except BrokenPipeError:  # the reader of the output went away (``beltdrive report DIR | head``)
        # stdout to /dev/null, so that Python's flush at exit does not fail again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "run":
        return _run(args)
    if args.command == "report":
        return _report(args)
    if args.command in ("plot", "animate", "export"):
        from .views import run_cli as _run_view

        return _run_view(args)
    if args.command == "analytic":
        from . import analytic

        return analytic.run_cli(args)
    if args.command in ("sweep", "reproduce"):
        return args.func(args)
    parser.print_help()
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
