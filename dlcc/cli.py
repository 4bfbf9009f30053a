"""``dlcc solve | show | plot``: a thin layer over the Python API.

Exit codes: 0 solved and converged; 1 a valid task that is infeasible or did not converge (with
the diagnosis); 2 bad input (the message names the problem and the fix, no traceback); 130
interrupted.

Interrupting ``dlcc solve`` (Ctrl-C or SIGTERM) stops the iteration: the folder gets a complete
result with status "interrupted" (the best payload found that meets the dynamics, not verified;
no figures, no HTML page). Once a result that does not verify is being solved again (a refinement),
only a verified result found so far is written, or nothing, as the run says. ``dlcc mintime`` keeps
the shortest time found so far that carries the load. A second Ctrl-C stops at once and writes
nothing new. A folder holding result.json is always complete: the trajectory CSVs are written
first, result.json last.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from . import interrupt
from .errors import DlccError
from .optimize import LP_SOLVERS, METHODS, TRANSCRIPTIONS, check_knots  # not dlcc.task: --help stays light

EXIT_OK, EXIT_INFEASIBLE, EXIT_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    p = argparse.ArgumentParser(prog="dlcc", description="Dynamic load carrying capacity of mobile manipulators.")
    p.add_argument("--version", action="version", version=f"dlcc {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve", help="largest payload and its trajectory for a task")
    s.add_argument("model", help="robot model: .urdf or .xacro with a mobile base joint")
    s.add_argument("task", help="task YAML file")
    s.add_argument("--out", default="dlcc_out", help="output folder (default: dlcc_out)")
    s.add_argument("--knots", type=int, default=None, help="override the task's number of knots m")
    s.add_argument("--max-knots", type=int, default=None, metavar="M",
                   help="a converged result that does not verify is solved again on twice the knots, "
                        "from itself, up to M knots (default: the task's max_knots, else 400)")
    s.add_argument("--transcription", choices=TRANSCRIPTIONS, default=None,
                   help="override the task's transcription of the dynamics")
    s.add_argument("--method", choices=METHODS, default="qp",
                   help="qp (default): the LP with a torque-rate price and a proximal term, solved as a QP; "
                        "ilp: the paper's LP per iteration")
    s.add_argument("--lp-solver", choices=LP_SOLVERS, default="clarabel",
                   help="the subproblems' solver: clarabel (default); piqp (PIQP's interior point with the "
                        "trust region as bounds; the piqp extra); or highs with --method ilp (HiGHS's "
                        "simplex from the last LP's basis; the highs extra)")
    s.add_argument("--formulation", choices=["sparse", "condensed"], default="sparse",
                   help="LP of one iteration: states as variables (sparse), or eliminated as in the "
                        "paper's eq 20-45 (condensed, dense: small knot counts only)")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    s.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    s.add_argument("--no-html", action="store_true", help="do not write the Meshcat HTML page")
    s.add_argument("--show", action="store_true", help="play the result in Meshcat afterwards")
    s.add_argument("--open", action="store_true", help="with --show: open a browser")
    v = sub.add_parser("show", help="play a result in Meshcat (or write a self-contained HTML page)")
    v.add_argument("dir", help="folder written by dlcc solve")
    v.add_argument("--html", default=None, help="write a self-contained HTML file instead of serving")
    v.add_argument("--at", type=float, default=None, metavar="SECONDS",
                   help="with --html: show the pose at this time, still, instead of the animation")
    v.add_argument("--open", action="store_true", help="open a browser on the served page")
    c = sub.add_parser("verify", help="re-simulate a result and check its torques between the knots")
    c.add_argument("dir", help="folder written by dlcc solve")
    g = sub.add_parser("plot", help="write the PNG figures of a result or of a sweep")
    g.add_argument("dir", help="folder written by dlcc solve, or by dlcc sweep")
    w = sub.add_parser("sweep", help="solve a task over a grid of one or more of its fields")
    w.add_argument("model", help="robot model: .urdf or .xacro")
    w.add_argument("task", help="task YAML file (the point the sweep varies)")
    w.add_argument("--vary", action="append", default=[], metavar="NAME=START:STOP:COUNT",
                   help="a numeric task field by its dotted name (time, goal.position.x, actuators.track.K1, "
                        "...) and its values, START:STOP:COUNT or A,B,C; repeat for a grid")
    w.add_argument("--sweep", default=None, metavar="FILE", help="sweep YAML with the fields under 'vary:'")
    w.add_argument("--out", default="dlcc_sweep", help="output folder (default: dlcc_sweep); run again to resume")
    w.add_argument("--knots", type=int, default=None, help="override the task's number of knots m")
    w.add_argument("--workers", type=int, default=None, help="local processes (default: one per core)")
    w.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the points on the Dask cluster of this scheduler (the dask extra)")
    w.add_argument("--warm-start", action="store_true",
                   help="start each point from its nearest solved neighbour's solution instead of the task's "
                        "guess (fewer iterations for most points, the same total time; the table then depends "
                        "on the order the points finish in)")
    w.add_argument("--no-plots", action="store_true", help="do not write the PNG figures of the sweep")
    t = sub.add_parser("mintime", help="the shortest motion time for which a task carries a payload")
    t.add_argument("model", help="robot model: .urdf or .xacro")
    t.add_argument("task", help="task YAML file (its time is where the search starts)")
    t.add_argument("--payload", type=float, required=True, metavar="KG", help="the load to carry [kg]")
    t.add_argument("--out", default="dlcc_mintime", help="output folder (default: dlcc_mintime)")
    t.add_argument("--tolerance", type=float, default=0.005,
                   help="relative width of the final bracket on T (default 0.005)")
    t.add_argument("--knots", type=int, default=None, help="override the task's number of knots m")
    t.add_argument("--warm-start", action="store_true",
                   help="start each solve from the solution at the nearest time solved so far")
    t.add_argument("--quiet", action="store_true", help="no progress lines")
    t.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    t.add_argument("--no-html", action="store_true", help="do not write the Meshcat HTML page")
    return p


def _check_show(args) -> None:
    """``dlcc show``'s options that only go together, and a page's path that names a file."""
    if args.html is None and args.at is not None:
        raise _usage("--at shows one pose on a written page: give it with --html PAGE.html.")
    if args.html is not None and args.open:
        raise _usage("--open opens a browser on the served page, and --html writes a page instead: give one.")
    if args.html is not None and Path(args.html).is_dir():
        from .result import PAGE_FILE

        raise _usage(f'--html "{args.html}" is a folder; pass the page\'s file name (such as '
                     f'{Path(args.html) / PAGE_FILE}).')


def _solve(args) -> int:
    from .solve import solve

    if args.open and not args.show:
        raise _usage("--open opens a browser on the page --show serves: give it with --show.")
    if args.knots is not None:
        check_knots(args.knots, "--knots")
    if args.max_knots is not None:
        check_knots(args.max_knots, "--max-knots")
    log = None if args.quiet else sys.stdout
    # a first Ctrl-C or SIGTERM ends the iteration, a second stops at once (and writes nothing)
    with interrupt.stop_on_signal(), _output_folder(Path(args.out)):
        result = solve(args.model, args.task, log=log, knots=args.knots, transcription=args.transcription,
                       formulation=args.formulation, method=args.method, max_knots=args.max_knots,
                       lp_solver=args.lp_solver)
        if args.quiet and result.status != "interrupted":
            print(result.message)
        out = None if result.nothing_kept else result.save(Path(args.out))
        stopped = interrupt.requested()
    if stopped:  # no figures, no page: the user asked to stop
        if result.nothing_kept:  # the reason is the progress log's last line, or said here
            print(f"dlcc: {result.message}" if args.quiet else "dlcc: interrupted: no verified result; nothing written")
        elif result.status == "interrupted":
            print(f"dlcc: interrupted: wrote {out}/ (status interrupted, {result.payload_kg:.4f} kg, "
                  f"{'verified' if result.verified else 'not verified'})")
        else:
            print(f"dlcc: interrupted after the solve ended: wrote {out}/ ({result.status}; no figures, no HTML page)")
        return result.exit_code
    if result.trajectory:
        _figures(out, args)
    print(f"wrote {out}/", file=sys.stdout)
    if args.show and result.trajectory:
        from .viz.meshcat_view import serve

        serve(out, open_browser=args.open)
    return result.exit_code


def _figures(out: Path, args) -> None:
    """The PNG figures and the Meshcat page of a result folder, unless the options leave them out."""
    if not args.no_plots:
        from .viz.plots import write_plots

        write_plots(out)
    if not args.no_html:
        from .result import PAGE_FILE
        from .viz.meshcat_view import write_html

        write_html(out, out / PAGE_FILE)


def _mintime(args) -> int:
    import json

    from .result import MINTIME_FILE, remove_result, write_atomic
    from .sweep.mintime import min_time

    if args.knots is not None:
        check_knots(args.knots, "--knots")
    out = Path(args.out)
    # a first Ctrl-C or SIGTERM stops the solve under way and ends the search, keeping the shortest time found
    with interrupt.stop_on_signal(), _output_folder(out):
        answer = min_time(args.model, args.task, args.payload, tolerance=args.tolerance, knots=args.knots,
                          warm=args.warm_start, log=None if args.quiet else sys.stdout)
        if args.quiet:
            print(answer.message)
        if answer.interrupted and answer.result is None:  # no time found that carries the load
            print("dlcc: interrupted: no motion time found that carries the load; nothing written")
            return answer.exit_code
        if answer.result is not None:
            answer.result.save(out)
        else:  # no time carries the load: no result, and none an earlier run left either
            remove_result(out)
        write_atomic(out / MINTIME_FILE, json.dumps(answer.summary(), indent=2) + "\n")
    if answer.interrupted:  # no figures, no page: the user asked to stop
        print(f"dlcc: interrupted: wrote {out}/ (the shortest time found so far, {answer.time_s:.4f} s, verified)")
        return answer.exit_code
    if answer.result is not None:
        _figures(out, args)
    print(f"wrote {out}/")
    return answer.exit_code


def _sweep(args) -> int:
    from .sweep.runner import TABLE_FILE, plan, run
    from .sweep.spec import load_sweep, parse_vary

    if args.knots is not None:
        check_knots(args.knots, "--knots")
    varies = [parse_vary(v) for v in args.vary] + (load_sweep(args.sweep) if args.sweep else [])
    with _output_folder(Path(args.out)):
        sweep = plan(args.model, args.task, varies, Path(args.out), args.knots)
        outcome = run(sweep, workers=args.workers, scheduler=args.scheduler, warm=args.warm_start)
    table = Path(args.out) / TABLE_FILE
    if outcome.interrupted:
        held = (f"{table} holds every point finished so far" if table.is_file() else
                "no point had finished, so the table is not written yet")
        print(f"dlcc: sweep interrupted; {held}. Run the same command again to solve the rest.", file=sys.stderr)
        return 130
    if not args.no_plots:
        from .viz.sweep_plots import write_sweep_plots

        for path in write_sweep_plots(Path(args.out)):
            print(f"wrote {path}")
    print(f"{outcome.solved} points solved ({outcome.failed} of them infeasible or failed) in "
          f"{outcome.wall_time_s:.1f} s, {outcome.skipped} already in the table; wrote {table}")
    return EXIT_OK


def _plot(out: Path) -> int:
    """The figures of a result folder, or of a sweep folder (one with a sweep.json)."""
    from .sweep.runner import SPEC_FILE, TABLE_FILE

    if (out / SPEC_FILE).is_file():
        from .viz.sweep_plots import sweep_data, write_sweep_plots

        if not (out / TABLE_FILE).is_file():
            raise _usage(f'"{out}" holds a sweep none of whose points has finished ({TABLE_FILE} is not written '
                         "yet); run the sweep to solve them.")
        paths = write_sweep_plots(out)
        if not paths:
            print(f"dlcc: a sweep over {len(sweep_data(out).names)} fields has no figure (one field: a curve, "
                  "two: a map).", file=sys.stderr)
    else:
        from .viz.plots import write_plots

        paths = write_plots(out)
    for path in paths:
        print(f"wrote {path}")
    return EXIT_OK


@contextlib.contextmanager
def _output_folder(out: Path):
    """Check before any work that ``out`` is a folder dlcc can write; a folder this created and left
    empty (bad input, a second interrupt, a stopped run with nothing to keep) is removed."""
    created = _writable_folder(out)
    try:
        yield out
    finally:  # also a run that ends keeping nothing (an interrupted refinement, an interrupted mintime)
        if created and created.is_dir() and not any(created.iterdir()):
            created.rmdir()


def _writable_folder(out: Path) -> Path | None:
    """Check before solving that ``out`` is a folder dlcc can write; returns it if it was created."""
    if out.exists() and not out.is_dir():
        raise _usage(f'output path "{out}" exists and is not a folder; pass a folder for --out.')
    import tempfile  # here: --help and argument errors do not need it

    created = None if out.exists() else out
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=out, prefix=".dlcc-probe-")
        probe.close()
    except OSError as exc:
        raise _usage(f'cannot write the output folder "{out}" ({exc.strerror}); pass a folder you can '
                     "write with --out.") from None
    return created


def _verify(out: Path) -> int:
    """Check a result folder again and say so; the folder is left as it is (its result.json holds the
    solve's own verification, and a sweep's table its points')."""
    from .result import load_result
    from .verify import record_verification, summary, verify

    result = load_result(out)
    if not result.trajectory:
        raise _usage(f'"{out}" holds a result without a trajectory ({result.status}); nothing to verify.')
    record_verification(result, verify(result))
    print(summary(result.verification))
    return EXIT_OK if result.verified else EXIT_INFEASIBLE


class _UsageError(DlccError):
    pass


def _usage(msg):
    return _UsageError(msg)


def main(argv=None) -> int:
    """Entry point of the ``dlcc`` console script; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "solve":
            return _solve(args)
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "mintime":
            return _mintime(args)
        if args.command == "verify":
            return _verify(Path(args.dir))
        if args.command == "plot":
            return _plot(Path(args.dir))
        if args.command == "show":
            from .viz.meshcat_view import serve, write_html

            _check_show(args)
            if args.html:
                path = write_html(Path(args.dir), Path(args.html), at_time=args.at)
                print(f"wrote {path}")
            else:
                serve(Path(args.dir), open_browser=args.open)
            return EXIT_OK
    except DlccError as exc:
        print(f"dlcc: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("dlcc: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader went away (``| head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_INFEASIBLE
    except Exception as exc:  # noqa: BLE001 -- a defect of dlcc's, not of the input: one line, the traceback in a file
        print(f"dlcc: internal error: {_internal_error(exc, argv)}", file=sys.stderr)
        return EXIT_INTERNAL
    return EXIT_INPUT


def _internal_error(exc: Exception, argv) -> str:
    """The paragraph for an exception dlcc did not expect, its traceback written to a file it names."""
    import tempfile
    import traceback

    what = f"{type(exc).__name__}: {exc}".strip()
    command = " ".join(sys.argv[:1] + list(sys.argv[1:] if argv is None else argv))
    try:
        fd, path = tempfile.mkstemp(prefix="dlcc-traceback-", suffix=".txt")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(f"{command}\n\n" + "".join(traceback.format_exception(exc)))
        where = f"the traceback is in {path}"
    except OSError:
        where = "its traceback could not be written to a file"
    return (f"{what}. This is a defect in dlcc, not in your model or task; {where}. Please report it with that "
            "file, the model and the task.")


if __name__ == "__main__":
    sys.exit(main())
