#!/usr/bin/env python3
"""Synthesise a controller from a plant parameter file and write its controller file (TOML).

The design choices come from the command line (defaults: DesignOptions and the isolation spec
of the C++ library), so a shipped file in data/controllers/ is reproducible from the command
recorded in its provenance note. The a posteriori checks (certification level 3) run at every
vertex of the full parameter box unless --no-posterior; the vertices the certificate covers
are those of the highest certified level's box.

Examples (the two shipped files):
    .venv/bin/python tools/make_default_controller.py --params paper_nominal \\
        --spec isolation --mode isolation --out data/controllers/default.toml
    .venv/bin/python tools/make_default_controller.py --params paper_nominal \\
        --spec isolation --mode scheduled --out data/controllers/scheduled.toml
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from pathlib import Path

from activeseat import _core, load_params, synthesis

SPECS = {
    "isolation": lambda plant: _core.isolation_design_spec(plant),
    "from_plant": lambda plant: _core.design_spec_from_plant(plant),
    "nominal": lambda plant: _core.nominal_design_spec(plant),
}


def _parser() -> argparse.ArgumentParser:
    defaults = _core.DesignOptions()
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--params", default="paper_nominal", help="shipped set name or params file")
    p.add_argument("--spec", choices=sorted(SPECS), default="isolation", help="design spec")
    p.add_argument(
        "--mode",
        choices=[m for m in _core.DesignMode.__members__],
        default=defaults.mode.name,
        help="second-pass design mode",
    )
    p.add_argument(
        "--delta", type=float, default=defaults.delta, help="gamma = (1+delta)*gamma_min"
    )
    p.add_argument("--second-pass-epsilon", type=float, default=defaults.second_pass_epsilon)
    p.add_argument("--gamma-rel-tol", type=float, default=defaults.gamma_rel_tol)
    p.add_argument("--skyhook", type=float, default=defaults.skyhook_N_s_per_m, help="N s/m")
    p.add_argument(
        "--cancellation", type=float, default=defaults.damping_cancellation_N_s_per_m, help="N s/m"
    )
    p.add_argument(
        "--stroke-stiffness",
        type=float,
        default=defaults.stroke_stiffness_N_per_m,
        help="scheduled mode: relative stiffness of the sigma = 0 target [N/m]",
    )
    p.add_argument(
        "--stroke-damping",
        type=float,
        default=defaults.stroke_damping_N_s_per_m,
        help="scheduled mode: relative damping of the sigma = 0 target [N s/m]",
    )
    p.add_argument(
        "--schedule",
        choices=[s for s in _core.GainSchedule.__members__ if s != "constant"],
        default=defaults.gain_schedule.name,
        help="scheduled mode: the scheduling signal",
    )
    p.add_argument(
        "--comfort-weight",
        type=float,
        default=defaults.comfort_target_weight,
        help="scheduled mode: weight of the sigma = 1 target against the sigma = 0 one",
    )
    p.add_argument("--schedule-width", type=float, default=defaults.schedule_width_m, help="m")
    p.add_argument("--schedule-exponent", type=float, default=defaults.schedule_exponent)
    p.add_argument(
        "--stopping-deceleration",
        type=float,
        default=defaults.stopping_deceleration_m_per_s2,
        help="a_p of the predicted stopping point [m/s^2]",
    )
    p.add_argument(
        "--epsilon-grid", default=None, help="comma-separated epsilon grid (default: the spec's)"
    )
    p.add_argument(
        "--certify-full-box",
        action=argparse.BooleanOptionalAction,
        default=defaults.certify_full_box,
        help="attempt certification level 2 (slow)",
    )
    p.add_argument(
        "--friction-compensation",
        type=float,
        default=None,
        help="Coulomb friction feed-forward f_c [N] (outside the certificate; default: the "
        "params' friction.f_c_N; 0 disables it)",
    )
    p.add_argument("--sample-time", type=float, default=0.002, help="controller sample time [s]")
    p.add_argument("--no-posterior", action="store_true", help="skip the level-3 checks")
    p.add_argument("--tau-grid-points", type=int, default=11, help="level-3 delay grid points")
    p.add_argument("--note", default="", help="free text for the provenance note")
    p.add_argument("--out", required=True, type=Path, help="controller file to write")
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = _parser().parse_args(argv)
    plant = load_params(args.params)
    spec = SPECS[args.spec](plant)
    if args.epsilon_grid:
        spec.epsilon_grid = [float(x) for x in args.epsilon_grid.split(",")]
    options = _core.DesignOptions(
        mode=_core.DesignMode.__members__[args.mode],
        delta=args.delta,
        second_pass_epsilon=args.second_pass_epsilon,
        gamma_rel_tol=args.gamma_rel_tol,
        skyhook_N_s_per_m=args.skyhook,
        damping_cancellation_N_s_per_m=args.cancellation,
        certify_full_box=args.certify_full_box,
        stroke_stiffness_N_per_m=args.stroke_stiffness,
        stroke_damping_N_s_per_m=args.stroke_damping,
        comfort_target_weight=args.comfort_weight,
        gain_schedule=_core.GainSchedule.__members__[args.schedule],
        schedule_width_m=args.schedule_width,
        schedule_exponent=args.schedule_exponent,
        stopping_deceleration_m_per_s2=args.stopping_deceleration,
    )
    print(f"designing ({args.spec} spec, {args.mode} mode) ...", file=sys.stderr)
    design = _core.design_controller(plant, spec, options)
    print(f"design: {design.status.name}: {design.message}", file=sys.stderr)
    if not all(math.isfinite(k) for k in design.K):
        print("no gain was synthesised; nothing written", file=sys.stderr)
        return 1

    posterior = None
    if not args.no_posterior:
        print("a posteriori checks over the full box ...", file=sys.stderr)
        levels = design.certification
        gains = [list(k) for k in design.gain_vertices()]
        posterior = synthesis.level3_check(
            gains, plant, spec, levels.level1, levels.level2, args.tau_grid_points
        )
        print(f"level 3: {posterior.status.name}: {posterior.message}", file=sys.stderr)
    if args.friction_compensation is not None and args.friction_compensation < 0:
        raise SystemExit(f"--friction-compensation = {args.friction_compensation} (must be >= 0)")
    command = "tools/make_default_controller.py " + shlex.join(argv)
    result = synthesis.Design(
        design,
        synthesis.Certification(
            design.K, design.certification.level1, design.certification.level2, posterior
        ),
    )
    f = synthesis.controller_file(
        result,
        plant,
        sample_time_s=args.sample_time,
        friction_compensation_N=args.friction_compensation,
        note=(args.note + "; " if args.note else "") + "made by: " + command,
    )
    f.provenance.params_file = str(args.params)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    _core.save_controller_file(f, args.out)
    print(
        f"wrote {args.out}: K = {list(f.controller.K)}, highest level "
        f"{f.certificate.highest_level}, level 3 "
        f"{f.certificate.level3.status if f.certificate.level3 else 'not run'}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
