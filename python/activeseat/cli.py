"""The `activeseat` command line."""

from __future__ import annotations

import argparse
import sys


def _cmd_demo(args: argparse.Namespace) -> int:
    from activeseat.demo import run_demo, summary_table

    results = run_demo(args.out, quick=args.quick, progress=not args.no_progress)
    print(summary_table(results))
    print(f"\nreport: {args.out}/report.md  ({results['elapsed_s']:.1f} s)")
    return 0


def _cmd_params(args: argparse.Namespace) -> int:
    from activeseat.params import load_params

    print(load_params(args.name).to_toml(), end="")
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
    params = sub.add_parser("params", help="print a parameter set as TOML")
    params.add_argument("name", help="shipped set (paper_nominal, ...) or a TOML path")
    params.set_defaults(func=_cmd_params)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"activeseat: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
