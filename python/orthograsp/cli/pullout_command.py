"""`orthograsp pullout CONCEPT [--set ...] --direction DEG --rate N/s [--threshold-mm MM] --out DIR`:
the pull-out test simulated on the settled grasp of the concept's dynamic run (docs/holding.md)."""
from __future__ import annotations

from .arguments import CliError, add_override_arguments, bounded, check_out, concept_overrides

__all__ = ["add_command"]


def add_command(sub) -> None:
    e = sub.add_parser("pullout", help="the pull-out test simulated: a pull on the settled object ramped up at a "
                                       "rate until it comes out (dynamic model; docs/holding.md)")
    e.add_argument("concept", help="concept file path or shipped concept name")
    add_override_arguments(e)
    e.add_argument("--direction", type=bounded(-1e100, "MAX_MAGNITUDE"), required=True, metavar="DEG",
                   help="the pull's direction in degrees counter-clockwise from world +x")
    e.add_argument("--rate", type=bounded(0.0, "MAX_MAGNITUDE", lo_open=True), required=True, metavar="N/s",
                   help="how fast the pull grows, N/s (> 0)")
    e.add_argument("--threshold-mm", type=bounded(0.0, "MAX_MAGNITUDE", lo_open=True), metavar="MM",
                   help="the object has escaped once its centre moved this far from the settled grasp (default: a "
                        "fraction of the object's radius, engine/pullout.py; docs/holding.md)")
    e.add_argument("--out", default="results/pullout", help="output directory: pullout.csv, pullout.json, "
                                                           "pullout.png (default results/pullout)")
    e.set_defaults(handler=_cmd_pullout)


def _cmd_pullout(args) -> int:
    from ..analyses.pullout import run_pullout
    from ..concepts import load_concept
    from ..engine.pullout import PulloutEnd
    from ..views.backend import use_agg

    check_out(args.out, directory=True)
    concept = load_concept(args.concept, concept_overrides(args))
    use_agg()
    threshold = None if args.threshold_mm is None else 1e-3 * args.threshold_mm
    try:
        result = run_pullout(concept, args.direction, args.rate, args.out, threshold_m=threshold)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print(f"peak {result.peak_force_N:.4g} N at {1e3 * result.displacement_at_peak_m:.4g} mm: {result.end} "
          f"({result.reason}); F_hold {result.F_hold_N:.4g} N, pull from t = {result.pull_start_s:.4g} s, "
          f"{result.chunks} chunks, {result.wall_s:.2f} s")
    print(f"written: {args.out}/pullout.csv, {args.out}/pullout.json, {args.out}/pullout.png")
    return 1 if result.end == PulloutEnd.FAILED else 0
