"""``wrc skills``: list the robot skills registered through the ``wrc.skills`` entry points
(:class:`executive.catalogue.InstalledSkills`)."""

from __future__ import annotations

import argparse
from typing import Any

from executive.commands.options import command


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``skills``."""
    p = command(subparsers, "skills", help="list the robot skills installed (the wrc.skills entry points), one line "
                                          "each: name and what it does", example="wrc skills")
    p.set_defaults(func=skills_main)
    return p


def skills_main(args: argparse.Namespace) -> int:
    """Print every registered skill's name and one-line description."""
    from executive.catalogue import InstalledSkills

    for name, description in InstalledSkills().describe():
        print(f"{name:<16} {description}")
    return 0
