"""``geardyn presets``: list the shipped parameter sets."""

from __future__ import annotations



def register(sub) -> None:
    p = sub.add_parser("presets", help="list presets with a one-line summary")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from geardyn.presets import list_presets

    presets = list_presets()
    if args.json:
        from geardyn.cli.common import print_json

        print_json({"presets": presets})
    else:
        width = max(len(n) for n in presets)
        for name, summary in presets.items():
            print(f"{name:<{width}}  {summary}")
    return 0
