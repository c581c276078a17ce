"""``crosswind schema KIND``: the JSON Schema of an input file kind, for editors and validators."""

from __future__ import annotations

import argparse

from ..inputs import SCHEMA_KINDS, schema_text
from .root import EXIT_OK


def register(p: argparse.ArgumentParser) -> None:
    p.description = ("Print the JSON Schema (draft 2020-12) of an input file kind. Point an editor's YAML support "
                     "at it to check a scenario file as it is typed; the same schemas ship inside the package "
                     "(crosswind/scenarios/inputs/schemas/KIND.schema.json).")
    p.add_argument("kind", choices=SCHEMA_KINDS, help="the file kind")
    p.set_defaults(func=run)


def run(args) -> int:
    print(schema_text(args.kind))
    return EXIT_OK
