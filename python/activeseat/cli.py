"""The `activeseat` command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _cmd_demo(args: argparse.Namespace) -> int:
    from activeseat.demo import run_demo, summary_table

    results = run_demo(args.out, quick=args.quick, progress=not args.no_progress)
    print(summary_table(results))
    print(f"\nreport: {args.out}/report.md  ({results['elapsed_s']:.1f} s)")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from activeseat.reproduce import run_reproduce, summary

    results = run_reproduce(
        args.out,
        controller=args.controller,
        params=args.params,
        quick=args.quick,
        progress=not args.no_progress,
    )
    print(summary(results))
    print(f"\nreport: {args.out}/report.md, results: {args.out}/results.json")
    return 0


def _cmd_certify(args: argparse.Namespace) -> int:

    from activeseat import _core, synthesis
    from activeseat.params import load_params

    path = Path(args.file)
    if not path.is_file():
        raise ValueError(f"certify: controller file '{path}' does not exist")
    f = _core.load_controller_file(str(path))
    before = _core.certificate_mismatch(f)
    plant = load_params(args.params or f.provenance.params_file or "paper_nominal")
    K = synthesis.law_gains(f.controller)
    levels = _core.certify_levels(plant, f.design_spec, list(K), args.full_box)
    post = None
    if not args.no_posterior:
        post = synthesis.level3_check(
            K, plant, f.design_spec, levels.level1, levels.level2 if args.full_box else None
        )
    _core.set_certificate(f, levels, post)
    out = Path(args.out) if args.out else path
    _core.save_controller_file(f, out)
    print(f"{path}: {'was bound' if not before else 'was not bound: ' + before}")
    print(
        f"re-certified ({len(K)} gain vertex{'es' if len(K) > 1 else ''}): highest "
        f"Theorem-1 level {f.certificate.highest_level}; level 3 "
        f"{f.certificate.level3.status if f.certificate.level3 else 'not run'}; wrote {out}"
    )
    return 0 if f.certificate.highest_level >= 1 else 1


def _cmd_campaign(args: argparse.Namespace) -> int:
    from activeseat import campaign

    study = campaign.load_study(args.study)
    out = args.out or f"out/campaign/{study.name}"
    result = campaign.run_study(
        study,
        out,
        executor=args.executor,
        address=args.address,
        workers=args.workers,
        progress=not args.no_progress,
    )
    print(campaign.summarize(result))
    files = campaign.write_summary(result, out)
    print(f"\nresults: {out}/parts/ (activeseat.campaign.load_results); ", end="")
    print(", ".join(str(f) for f in files))
    return 0


def _cmd_params(args: argparse.Namespace) -> int:
    from activeseat.params import load_params

    print(load_params(args.name).to_toml(), end="")
    return 0


def _name_values(items: list[str], option: str, need_value: bool) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        name = name.strip()
        if not name or (need_value and not sep):
            raise ValueError(f"{option} {item!r}: expected NAME=VALUE")
        try:
            out[name] = float(value) if sep else None
        except ValueError:
            raise ValueError(f"{option} {item!r}: '{value}' is not a number") from None
    return out


def _fit_outputs(out: str, stem: str) -> tuple[Path, Path, Path]:
    """(params TOML, overlay PNG, JSON report): ``out`` is a folder, or a ``.toml`` path (the
    plot and the report beside it)."""
    path = Path(out)
    if path.suffix.lower() == ".toml":
        base = path.with_suffix("")
    else:
        base = path / stem
        path = base.with_suffix(".toml")
    return path, base.with_name(base.name + "_overlay.png"), base.with_suffix(".json")


def _cmd_fit(args: argparse.Namespace) -> int:
    from activeseat import identify, io
    from activeseat.params import save_params

    logs = [io.load_log(p) for p in args.logs]
    validation = [io.load_log(p) for p in args.validation or ()]
    schemas = {log.schema for log in logs}
    if len(schemas) != 1:
        raise ValueError(f"fit: the logs mix schemas {sorted(schemas)}")
    model = args.model or ("component" if schemas == {"component"} else "1dof")
    initial = _name_values(args.set, "--set", need_value=True)
    fix = _name_values(args.fix, "--fix", need_value=False)
    initial.update({k: v for k, v in fix.items() if v is not None})
    common = dict(
        validation=validation or None,
        initial=initial,
        fixed=list(fix),
        free=args.free or None,
        loss=args.loss,
        num_starts=args.starts,
        seed=args.seed,
        progress=False if args.no_progress else None,
    )
    if args.loss_scale is not None:
        common["loss_scale"] = args.loss_scale
    common["std_errors"] = args.std_errors
    plant_only = {
        "--interpolation": args.interpolation,
        "--initial-state": args.initial_state,
        "--skip": args.skip,
        "--periodic": args.periodic or None,
    }
    if model == "component":
        given = [k for k, v in plant_only.items() if v is not None]
        if given:
            raise ValueError(f"fit: {', '.join(given)} apply to plant logs only")
        result = identify.fit_component(logs, h0_m=args.h0, **common)
    else:
        if args.h0 is not None:
            raise ValueError("fit: --h0 applies to component logs only")
        result = identify.fit_plant(
            logs,
            model=model,
            interpolation=args.interpolation,
            initial_state=args.initial_state or "free",
            skip_s=args.skip or 0.0,
            periodic=bool(args.periodic),
            **common,
        )
    print(result.report())
    if result.status == identify.FitStatus.failed:
        # Nothing usable: leave --out untouched.
        print(f"activeseat: the fit failed ({result.message}); nothing written", file=sys.stderr)
        return 1
    stem = f"identified_{result.model}"
    toml_path, png_path, json_path = _fit_outputs(args.out, stem)
    # Everything that can fail comes before the first write: the params of a usable fit, the
    # plot (to a temporary name); --out then holds all the outputs or none.
    params = identify.to_plant_params(result, args.base, toml_path.stem) if result.ok else None
    png_path.parent.mkdir(parents=True, exist_ok=True)
    tmp_png = png_path.with_name(png_path.stem + ".partial" + png_path.suffix)
    try:
        identify.plot_fit(result, logs, tmp_png, validation=validation)
        json_path.write_text(json.dumps(result.to_dict(), indent=2, ensure_ascii=False) + "\n")
        tmp_png.replace(png_path)
    finally:
        tmp_png.unlink(missing_ok=True)
    print(f"\nfit report: {json_path}\noverlay plot: {png_path}")
    if params is None:
        print(
            f"activeseat: fit not usable ({result.status.name}); no params written", file=sys.stderr
        )
        return 1
    save_params(params, toml_path)
    print(f"identified params: {toml_path}  (base: {args.base})")
    return 0


def _cmd_rig(args: argparse.Namespace) -> int:
    import os

    from activeseat.rig import RigClient, RigError, RigPeerError

    path = args.socket or os.environ.get("ACTIVESEAT_SOCKET")
    if not path:
        raise ValueError("rig: --socket is not given and ACTIVESEAT_SOCKET is not set")
    action = args.action
    try:
        with RigClient(path, timeout_s=args.timeout, expected_uids=args.expected_uid) as client:
            if action in ("status", "stats", "arm", "disarm", "reset", "shutdown"):
                result = getattr(client, action)()
            elif action == "log":
                if args.what == "start":
                    result = client.start_log(args.path, format=args.format)
                else:
                    result = client.stop_log()
            elif action == "load-controller":
                result = client.load_controller(args.path)
            elif action == "excite":
                if args.spec == "stop":
                    result = client.stop_excitation()
                else:
                    result = client.start_excitation(args.spec, duration_s=args.duration)
            else:  # pragma: no cover - argparse restricts the choices
                raise ValueError(f"rig: unknown action {action!r}")
    except RigError as exc:
        print(f"activeseat: rig {action}: {exc.code}: {exc.message}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1
    except (ConnectionError, TimeoutError, RigPeerError) as exc:
        print(f"activeseat: rig {action}: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(result, indent=2, ensure_ascii=False))
    return 0


def main(argv: list[str] | None = None) -> int:
    from activeseat import __version__

    parser = argparse.ArgumentParser(prog="activeseat", description=__doc__)
    parser.add_argument("--version", action="version", version=f"activeseat {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="simulate the passive seats; write figures and a report")
    demo.add_argument("--out", default="out", help="output folder (default: out)")
    demo.add_argument("--quick", action="store_true", help="short run (for tests)")
    demo.add_argument("--no-progress", action="store_true", help="no progress bar")
    demo.set_defaults(func=_cmd_demo)
    rep = sub.add_parser(
        "reproduce",
        help="reproduce the paper's evaluation of a controller; write figures and a report",
        description="Synthesises the default design for --params (or loads --controller), then "
        "runs the stepped-sine and random scenarios, the perturbed plant, an input-level sweep, "
        "ISO 7096 EM classes, a shock and a delay sweep in the nonlinear simulator. Writes PNG "
        "figures, report.md, results.json and the controller file used to --out.",
    )
    rep.add_argument("--controller", help="controller file (TOML) to evaluate instead")
    rep.add_argument("--params", default="paper_nominal", help="plant the design is made for")
    rep.add_argument("--out", default="out", help="output folder (default: out)")
    rep.add_argument("--quick", action="store_true", help="short run (for tests)")
    rep.add_argument("--no-progress", action="store_true", help="no progress bar")
    rep.set_defaults(func=_cmd_reproduce)
    cert = sub.add_parser(
        "certify",
        help="re-run the certification of a controller file's law and rewrite its certificate",
        description="Certifies the gain (or scheduled gain) in FILE for its design spec: levels "
        "1 and 2 (Theorem 1) and level 3 (a posteriori checks), then writes the certificate bound "
        "to the law by its digest. Exit status 1 if level 1 is not reached.",
    )
    cert.add_argument("file", help="controller file (TOML)")
    cert.add_argument("--params", help="plant (default: the file's provenance.params_file)")
    cert.add_argument("--out", help="write here instead of rewriting FILE")
    cert.add_argument(
        "--full-box", action=argparse.BooleanOptionalAction, default=True, help="attempt level 2"
    )
    cert.add_argument("--no-posterior", action="store_true", help="skip level 3")
    cert.set_defaults(func=_cmd_certify)
    camp = sub.add_parser(
        "campaign",
        help="run (or resume) a robustness study over plant, delay, excitation and controllers",
        description="Runs the study file's runs (batched) on the chosen executor and writes "
        "Parquet parts to --out; running again on the same folder resumes.",
    )
    camp.add_argument("study", help="study TOML file ([study], [axes], [targets])")
    camp.add_argument(
        "--executor", default="local", choices=("serial", "local", "threads", "dask", "ray")
    )
    camp.add_argument("--address", help="Dask scheduler or Ray cluster address")
    camp.add_argument("--workers", type=int, help="local workers (default: all cores)")
    camp.add_argument("--out", help="results folder (default: out/campaign/<study name>)")
    camp.add_argument("--no-progress", action="store_true", help="no progress bar")
    camp.set_defaults(func=_cmd_campaign)
    params = sub.add_parser("params", help="print a parameter set as TOML")
    params.add_argument("name", help="shipped set (paper_nominal, ...) or a TOML path")
    params.set_defaults(func=_cmd_params)
    fit = sub.add_parser(
        "fit",
        help="identify friction/hysteresis or the plant from rig logs; write params and plots",
        description="Fits the component model (component logs) or the 1-DOF/2-DOF plant (plant "
        "logs, output error) with Ceres, prints the report table, saves an overlay plot of "
        "measured and fitted data and writes the identified values into a params TOML.",
    )
    fit.add_argument("logs", nargs="+", metavar="LOG", help="rig log(s) (.csv/.h5), fitted jointly")
    fit.add_argument(
        "--model",
        choices=("component", "1dof", "2dof"),
        help="model structure (default: component for component logs, 1dof for plant logs)",
    )
    fit.add_argument(
        "--out",
        default="out/fit",
        help="output folder, or a .toml path for the params (plot beside it; default: out/fit)",
    )
    fit.add_argument("--validation", action="append", metavar="LOG", help="held-out log")
    fit.add_argument("--base", default="paper_nominal", help="params the fit is written into")
    fit.add_argument("--starts", type=int, default=4, help="multi-start count (default: 4)")
    fit.add_argument("--seed", type=int, default=1, help="seed of the random starts")
    fit.add_argument("--loss", default="trivial", choices=("trivial", "huber", "cauchy"))
    fit.add_argument("--loss-scale", type=float, help="robust loss scale [N or m]")
    fit.add_argument(
        "--set", action="append", metavar="NAME=VALUE", help="start value of a parameter"
    )
    fit.add_argument(
        "--fix",
        action="append",
        metavar="NAME[=VALUE]",
        help="hold a parameter fixed (e.g. the weighed mass: --fix m_kg=83)",
    )
    fit.add_argument("--free", action="append", metavar="NAME", help="free a parameter (e.g. n)")
    fit.add_argument("--h0", type=float, help="equilibrium height h0 [m] for height logs")
    fit.add_argument(
        "--interpolation",
        choices=("zoh", "linear", "cubic", "bandlimited"),
        help="input interpolation of every plant input (default: zoh for command, bandlimited "
        "for actuator_force and platform_acceleration, or the logs' metadata)",
    )
    fit.add_argument(
        "--initial-state",
        choices=("free", "rest"),
        help="plant records' initial state: fitted x0, ẋ0, z0 (free, default) or at rest",
    )
    fit.add_argument("--skip", type=float, help="seconds at the start left out of the cost")
    fit.add_argument(
        "--periodic", action="store_true", help="the plant logs are periods of the excitation"
    )
    fit.add_argument(
        "--std-errors",
        choices=("classic", "sandwich"),
        default="classic",
        help="standard errors: classic, or Newey–West sandwich for autocorrelated residuals",
    )
    fit.add_argument("--no-progress", action="store_true", help="no progress bar")
    fit.set_defaults(func=_cmd_fit)
    rig = sub.add_parser(
        "rig",
        help="talk to a running activeseatd: status, stats, arm, disarm, reset, log, ...",
        description="Sends one request to the rig daemon's control socket (--socket, or "
        "$ACTIVESEAT_SOCKET) and prints the reply as JSON. Exit code 1 if the daemon refused "
        "or cannot be reached, 2 if the request was invalid.",
    )
    rig.add_argument("--socket", help="the daemon's control socket ([control] socket)")
    rig.add_argument("--timeout", type=float, default=5.0, help="reply timeout [s] (default: 5)")
    rig.add_argument(
        "--expected-uid",
        type=int,
        action="append",
        metavar="UID",
        help="the uid the daemon runs as (repeatable; default: root or the current user); a "
        "server running as another uid is refused before anything is sent",
    )
    rig_sub = rig.add_subparsers(dest="action", required=True)
    for name, text in (
        ("status", "state, faults, backend, controller, logging"),
        ("stats", "loop statistics and the jitter histogram"),
        ("arm", "arm the drive (ramped)"),
        ("disarm", "disarm the drive (ramped)"),
        ("reset", "clear a latched fault"),
        ("shutdown", "ramp down, safe output, flush the log, exit"),
    ):
        rig_sub.add_parser(name, help=text)
    log = rig_sub.add_parser("log", help="start or stop telemetry logging")
    log.add_argument("what", choices=("start", "stop"))
    log.add_argument(
        "path",
        nargs="?",
        help="log file name in the daemon's [log] dir (.h5 or .csv; default: chosen by it)",
    )
    log.add_argument("--format", choices=("hdf5", "csv"), help="file format (default: suffix)")
    load = rig_sub.add_parser("load-controller", help="load a controller file (while idle)")
    load.add_argument("path", help="controller TOML file")
    excite = rig_sub.add_parser("excite", help="start ('stop': stop) a platform excitation")
    excite.add_argument("spec", help="sine:F:A, stepped_sine:F0:F1:A, random:RMS, EMn, shock:PEAK")
    excite.add_argument("--duration", type=float, help="duration [s] (default: the profile's)")
    rig.set_defaults(func=_cmd_rig)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:  # bad input, or a file that cannot be read or written
        print(f"activeseat: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
