"""`texlab list`: the techniques, their options, values, defaults and keys."""

from __future__ import annotations

import json

from app.errors import EXIT_OK

NAME = "list"
HELP = "list the techniques, their options, values and keys"
EXAMPLE = "texlab list --json"


def arguments(listing) -> None:
    listing.add_argument("--json", action="store_true", help="machine-readable output")


def run(args) -> int:
    from app.techniques import TECHNIQUES
    from app.techniques.base import format_value

    listing = [{"number": number, "name": t.name, "title": t.title, "summary": t.summary,
                "options": [{"name": o.name, "key": o.key, "values": list(o.values),
                             "default": o.default, "doc": o.doc,
                             "range": o.domain.describe() if o.domain else None}
                            for o in t.options]}
               for number, t in enumerate(TECHNIQUES, start=1)]
    if args.json:
        print(json.dumps(listing, indent=2))
        return EXIT_OK
    for entry in listing:
        print(f"{entry['number']}  {entry['name']}: {entry['summary']}")
        for option in entry["options"]:
            values = " | ".join(f"{v}*" if v == option["default"] else str(v)
                                for v in option["values"])
            if option["range"]:  # a range or vector: what it takes, and its default
                values = f"{option['range']} (default {format_value(option['default'])})"
            print(f"   [{option['key']}] {option['name']:<14} {values}")
            print(f"       {option['doc']}")
    print("keys: number = technique, letter = next value, Shift+letter = previous value; "
          "H help, P/F12 screenshot, R reload shaders, Space pause, Esc quit")
    return EXIT_OK
