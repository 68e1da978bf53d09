"""The Rerun viewer's options, one set for every command that runs or replays an episode (``wrc run``, ``wrc record``,
``wrc viz run``): :func:`add_viewer_options` adds them, :func:`viewing` opens the viewer they ask for (or none) for
a block and closes it after.
Light: the viewer (``executive.rerun_view``, the ``[viz]`` extra) is imported only when one is asked for.

    --rerun [FILE.rrd]     no file: spawn a viewer; a file: save the recording there
    --rerun-connect ADDR   send the recording to a running viewer (e.g. rerun+http://127.0.0.1:9876/proxy)
    --log-poses            the run log also holds the scene, the poses and the camera image (implied by --rerun)
    --rerun-summary        (``viz run``) print each entity path of the saved recording and its rows
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

SPAWN = "spawn"
"""``--rerun`` without a file: spawn a viewer."""


def add_viewer_options(parser: argparse.ArgumentParser, *, replay: bool = False, log: bool = True) -> None:
    """Add the viewer's options to ``parser`` (``replay``: a command reading a finished run, which has no
    ``--log-poses`` and can print what it saved; ``log=False``: a command whose file has no place for poses,
    ``wrc record``)."""
    parser.add_argument("--rerun", nargs="?", const=SPAWN, metavar="FILE.rrd",
                        help="show the run in Rerun: spawn a viewer, or save its recording to FILE.rrd (needs the "
                             "[viz] extra)")
    parser.add_argument("--rerun-connect", metavar="ADDR",
                        help="send the run to a running Rerun viewer at ADDR (rerun+http://HOST:PORT/proxy)")
    if replay:
        parser.add_argument("--rerun-summary", action="store_true",
                            help="after saving, print each entity path of the recording with its rows")
    elif log:
        parser.add_argument("--log-poses", action="store_true",
                            help="also log the scene, the bodies' poses at the tick rate and the camera image at "
                                 "its rate to the run log (what a replay needs; implied by --rerun)")


def wants_viewer(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "rerun", None) or getattr(args, "rerun_connect", None))


def log_poses(args: argparse.Namespace) -> bool:
    """Whether the run log gets the scene, poses and images (``--log-poses``, a viewer, or ``--mcap``)."""
    return bool(getattr(args, "log_poses", False)) or wants_viewer(args) or bool(getattr(args, "mcap", None))


@contextmanager
def viewing(args: argparse.Namespace, *, name: str, agents: Sequence[str] = ("robot",),
            camera: bool = True) -> Iterator[Any]:
    """The viewer (``executive.rerun_view.RerunView``) the options ask for, or None, for the block; on leaving it
    the viewer is flushed and closed, and where its recording went is said."""
    if not wants_viewer(args):
        yield None
        return
    from executive.rerun_view import ViewerTarget, close_view, open_view

    rerun = getattr(args, "rerun", None)
    target = ViewerTarget(spawn=rerun == SPAWN, save=rerun if rerun not in (None, SPAWN) else None,
                          connect=getattr(args, "rerun_connect", None))
    viewer = open_view(target, name=name, agents=agents, camera=camera)
    try:
        yield viewer
    finally:
        close_view(viewer)
        if rerun not in (None, SPAWN):
            print(f"rerun recording {rerun}")


def replay_viewer(args: argparse.Namespace) -> None:
    """``wrc viz run RUN.jsonl --rerun ...``: every record of the run log ``args.runlog``, in order, through the
    viewer (its robots and camera from the log); with ``--rerun-summary`` print what the saved recording holds."""
    import json

    from executive.runlog import read_runlog

    log = read_runlog(args.runlog)  # checked whole before anything is logged
    agents = log.agents() or ["robot"]
    camera = bool(log.images)
    with viewing(args, name=f"wrc viz run {args.runlog}", agents=agents, camera=camera) as viewer:
        with open(args.runlog, encoding="utf-8") as lines:
            for line in lines:
                if line.strip():
                    try:
                        viewer.add(json.loads(line))
                    except json.JSONDecodeError:
                        break  # a truncated last line (read_runlog has warned)
    rerun = getattr(args, "rerun", None)
    if getattr(args, "rerun_summary", False) and rerun not in (None, SPAWN):
        from executive.rerun_view import rrd_summary

        for entity, components in sorted(rrd_summary(rerun).items()):
            print(f"{entity}: " + ", ".join(f"{name} {rows}" for name, rows in sorted(components.items())))
