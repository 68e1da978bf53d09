"""``wrc skills``: list the robot skills registered through the ``wrc.skills`` entry points
(:class:`executive.catalogue.InstalledSkills`)."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``skills``."""
    p: argparse.ArgumentParser = subparsers.add_parser("skills", help="list the registered robot skills")
    p.set_defaults(func=skills_main)
    return p


def skills_main(args: argparse.Namespace) -> int:
    """Print every registered skill's name and one-line description."""
    from executive.catalogue import InstalledSkills

    for name, description in InstalledSkills().describe():
        print(f"{name:<16} {description}")
    return 0
