"""``wrc export-run RUN.jsonl --format mcap -o run.mcap``: a run log in a format other tools open.

:func:`add_parser` is the ``wrc.commands`` entry point ``export-run``. ``mcap`` (the only format so far) is an MCAP
file typed for ROS 2 (:mod:`executive.mcap_export`, ``docs/ros2.md``), which Foxglove opens; it needs the ``[viz]``
extra (``mcap``, ``mcap-ros2-support``).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from executive.commands import missing

FORMATS = ("mcap",)
"""The formats ``export-run`` writes."""


def run(args: argparse.Namespace) -> int:
    """Export the run log and list the channels written."""
    try:
        from executive.mcap_export import export_mcap  # noqa: PLC0415 - imported when the command runs
        import mcap_ros2.writer  # noqa: F401, PLC0415 - the [viz] extra: say so before reading anything
    except ImportError as err:
        raise missing("executive.mcap_export", err) from err
    exported = export_mcap(args.runlog, args.output)
    for warning in exported.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"wrote {exported.path}: {len(exported.channels)} channels, {exported.messages} messages")
    for channel in sorted(exported.channels, key=lambda c: c.topic):
        print(f"  {channel.topic}  {channel.schema}  {channel.messages}")
    return 0


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``export-run``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "export-run", help="convert a run log to MCAP typed for ROS 2 (opens in Foxglove)",
        description="Write a run log (wrc run --log) as an MCAP file of ROS 2 messages on simulated time: tf from "
                    "the pose records, joint states, the camera's label image, the tree, decisions, monitored "
                    "variables and guards, events and the outcome. See docs/ros2.md. Example: "
                    "wrc export-run out/run.jsonl --format mcap -o out/run.mcap")
    p.add_argument("runlog", metavar="RUN.jsonl", help="the run log")
    p.add_argument("--format", choices=FORMATS, default="mcap", help="output format (default mcap)")
    p.add_argument("-o", "--output", required=True, metavar="FILE.mcap", help="the file to write")
    p.set_defaults(func=run)
    return p
