"""`orthograsp escape CONCEPT [--set ...] --directions N --out DIR`: the frictionless static
escape force round the object of one case (docs/holding.md)."""
from __future__ import annotations

import math

from .arguments import CliError, add_override_arguments, check_out, concept_overrides, whole

__all__ = ["add_command", "escape_directions"]


def add_command(sub) -> None:
    e = sub.add_parser("escape", help="the escape force of the static grasp against an in-plane pull on the "
                                      "object, per direction (frictionless, quasi-static; docs/holding.md)")
    e.add_argument("concept", help="concept file path or shipped concept name")
    add_override_arguments(e)
    e.add_argument("--directions", type=whole(1, "MAX_ESCAPE_DIRECTIONS"), default=36,
                   help="pull directions evenly round the circle from world +x (default 36: every 10 degrees)")
    e.add_argument("--direction", action="append", type=str, metavar="DEG",
                   help="a pull direction in degrees counter-clockwise from world +x (repeatable; replaces "
                        "--directions)")
    e.add_argument("--out", required=True, help="output directory: escape.csv, escape.json, escape.png")
    e.set_defaults(handler=_cmd_escape)


def escape_directions(count: int, explicit: "list[str] | None", flag: str = "--direction") -> "list[float]":
    """The directions in degrees: the explicit ones (each finite), else `count` round the circle."""
    from ..engine.escape import direction_grid

    if not explicit:
        return direction_grid(count)
    out = []
    for text in explicit:
        try:
            value = float(text)
        except ValueError:
            raise CliError(f"{flag}: expected a number of degrees, got {text!r}") from None
        if not math.isfinite(value):
            raise CliError(f"{flag}: the direction must be finite, got {text!r}")
        out.append(value)
    return out


def _cmd_escape(args) -> int:
    from ..analyses.escape import run_escape
    from ..concepts import load_concept
    from ..views.backend import use_agg

    check_out(args.out, directory=True)
    directions = escape_directions(args.directions, args.direction)
    concept = load_concept(args.concept, concept_overrides(args))
    use_agg()
    try:
        polar = run_escape(concept, directions, args.out)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    for d in polar.directions:
        force = f"{d.F_escape_N:10.4g} N" if d.F_escape_N is not None else f"withheld (held to {d.F_held_N:.4g} N)"
        print(f"{d.direction_deg:8.3f} deg  F_escape {force}  {d.end}")
    weakest = (f"{polar.F_escape_min_N:.4g} N at {polar.F_escape_min_direction_deg:g} deg"
               if polar.F_escape_min_N is not None else f"withheld: {polar.withheld_because}")
    print(f"F_escape_min {weakest} (F_hold {polar.F_hold_N:.4g} N; {polar.time_s:.3f} s)")
    print(f"written: {args.out}/escape.csv, {args.out}/escape.json, {args.out}/escape.png")
    return 0
