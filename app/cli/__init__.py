"""texlab's command line: `texlab COMMAND ...` (also `python -m app`).

One module per command in this package, each with its NAME, HELP, EXAMPLE, its
`arguments(parser)` and its `run(args)`; COMMANDS lists them in the order `texlab --help`
shows them. The options several commands share are declared in options.py, the argument
types (numeric ranges included) in types.py, the output guard in output.py, the steps
several commands take in steps.py. A command's arguments are added when it is the one
parsed (Commands), so its registries are imported for it alone.

Exit codes: 0 success; 1 an internal error (a bug: the traceback is printed), and for
`compare`, a case outside its tolerance; 2 bad input or usage (one line naming the file or
option and the reason); 3 no OpenGL context could be created (the line names the packages).
"""

from __future__ import annotations

import argparse
import re
import sys

from app.cli import (
    bake,
    bench,
    code,
    compare,
    fingerprint,
    gallery,
    listing,
    mipchain,
    mutants,
    normalmap,
    probe,
    run,
    seamless,
    shot,
    studio,
    tour,
)
from app.cli.options import EPILOG
from app.errors import EXIT_OK, TexlabError, UsageError

COMMANDS = (run, shot, tour, gallery, listing, mipchain, normalmap, studio, seamless, bake,
            bench, probe, compare, mutants, fingerprint, code)


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (exit 2), not usage + message."""

    def error(self, message):
        # a range type's `argument --jobs: must be ...` reads `--jobs must be ...`
        message = re.sub(r"^argument ([^:]+): must be ", r"\1 must be ", message)
        command = self.prog.removeprefix("texlab").strip()
        raise UsageError(f"{command}: {message}" if command else message)


class Commands(argparse._SubParsersAction):
    """The commands' sub-parsers, each given its arguments only when its command is parsed:
    so a command's start-up imports its own registries (techniques, models, bench items,
    backends...) and nobody else's."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.pending = {}  # command name -> its arguments(parser), not called yet

    def __call__(self, parser, namespace, values, option_string=None):
        arguments = self.pending.pop(values[0], None)
        if arguments is not None:
            arguments(self.choices[values[0]])
        super().__call__(parser, namespace, values, option_string)


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not hasattr(args, "handler"):
            parser.print_help()
            return EXIT_OK
        return args.handler(args) or EXIT_OK
    except TexlabError as error:
        print(f"texlab: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("texlab: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK


def build_parser() -> Parser:
    parser = Parser(prog="texlab", description="Texture mapping on real GPU hardware, checked "
                    "pixel by pixel against a CPU reference renderer written from the OpenGL "
                    "specification.\n\nexamples:\n  texlab run                      the window "
                    "(keys: H for help)\n  texlab gallery -o gallery       every technique, "
                    "headless\n  texlab COMMAND --help           what a command does, with "
                    "an example", epilog=EPILOG,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(title="commands", metavar="COMMAND", action=Commands)
    for command in COMMANDS:
        sub = commands.add_parser(command.NAME, help=command.HELP,
                                  description=f"{command.HELP}\n\nexample:\n"
                                  f"  {command.EXAMPLE}", epilog=EPILOG,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
        sub.set_defaults(handler=command.run)
        commands.pending[command.NAME] = command.arguments
    return parser
