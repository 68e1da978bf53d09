"""`Physics`: one PyBullet client (no module globals): fixed 240 Hz step, gravity, floor, post-step hooks, save/restore.

PyBullet is imported here, once, by :func:`quiet_import` (without the build banner it prints); every module of the simulator
takes it from here (``from sim.physics import pybullet as p``).
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import Callable

import numpy as np

from sim.silence import silenced

PostStepHook = Callable[["Physics"], None]


def quiet_import() -> ModuleType:
    """``import pybullet``, with what its C code prints on import (``pybullet build time: ...``, to standard error
    in the wheels of PyPI, to standard output in some builds) :func:`sim.silence.silenced` (an import error is still
    raised as usual)."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    with silenced():
        import pybullet
    return pybullet


pybullet = quiet_import()
p = pybullet


class NoDisplay(ValueError):
    """``--gui`` asked for where no display can be opened."""


def check_display() -> None:
    """Raise :class:`NoDisplay` unless an X display can be opened (``DISPLAY`` set and ``XOpenDisplay`` taking
    it, when libX11 is there to ask): PyBullet's GUI would otherwise print only its X error."""
    display = os.environ.get("DISPLAY", "")
    hint = "run without --gui or under xvfb-run"
    if not display:
        raise NoDisplay(f"--gui needs a display (DISPLAY is not set); {hint}")
    name = ctypes.util.find_library("X11")
    if name is None:
        return
    x11 = ctypes.CDLL(name)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    handle = x11.XOpenDisplay(display.encode())
    if not handle:
        raise NoDisplay(f"--gui needs a display (cannot open DISPLAY {display!r}); {hint}")
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    x11.XCloseDisplay(handle)


def connect(gui: bool = False) -> int:
    """Open a PyBullet client: DIRECT (headless) by default, GUI on request (:func:`check_display` first); returns
    the client id."""
    if gui:
        check_display()
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise RuntimeError(f"could not connect to PyBullet ({'GUI' if gui else 'DIRECT'})")
    return client


def joint_states(body: int, joints: Sequence[int], field: int, client: int) -> np.ndarray:
    """One field of ``getJointStates`` for ``joints`` of ``body``, in their order: 0 positions, 1 velocities."""
    states = p.getJointStates(body, joints, physicsClientId=client)
    return np.fromiter((s[field] for s in states), float, len(joints))


class Physics:
    """A physics world owning a PyBullet client.

    Args:
        gui: Open a GUI client instead of DIRECT.
        timestep: Seconds per step (default 1/240).
        gravity: World z gravity (m/s²).
        floor: Add a static floor whose top face is the plane z = 0 (`floor_id`).

    Hooks added with `add_post_step_hook(fn)` are called as `fn(physics)` after every simulation step, in order.
    """

    def __init__(self, gui: bool = False, timestep: float = 1.0 / 240.0, gravity: float = -9.81,
                 floor: bool = True) -> None:
        if timestep <= 0:
            raise ValueError(f"timestep must be > 0, got {timestep}")
        self.client: int = connect(gui)
        self.timestep = timestep
        self._steps = 0
        self._saved: dict[int, int] = {}
        self.post_step_hooks: list[PostStepHook] = []
        p.setTimeStep(timestep, physicsClientId=self.client)
        p.setGravity(0, 0, gravity, physicsClientId=self.client)
        self.floor_id: int | None = None
        if floor:
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[50, 50, 0.05], physicsClientId=self.client)
            visual = p.createVisualShape(p.GEOM_BOX, halfExtents=[50, 50, 0.05], rgbaColor=[0.8, 0.8, 0.8, 1],
                                         physicsClientId=self.client)
            self.floor_id = p.createMultiBody(0, shape, visual, basePosition=[0, 0, -0.05],
                                              physicsClientId=self.client)

    @property
    def time(self) -> float:
        """Simulated time (s) since creation (restored by `restore`)."""
        return self._steps * self.timestep

    @property
    def steps(self) -> int:
        """Number of steps taken."""
        return self._steps

    def add_post_step_hook(self, hook: PostStepHook) -> None:
        """Call `hook(self)` after every step."""
        self.post_step_hooks.append(hook)

    def remove_post_step_hook(self, hook: PostStepHook) -> None:
        """Stop calling `hook`; raises ValueError if it was not added."""
        self.post_step_hooks.remove(hook)

    def step(self, n: int = 1) -> None:
        """Advance `n` steps, running the post-step hooks after each."""
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.client)
            self._steps += 1
            for hook in self.post_step_hooks:
                hook(self)

    def save(self) -> int:
        """Snapshot the world in memory (saveState); returns its id. Python-side state (e.g. constraints
        owned by SimRobot) is not part of it."""
        state = p.saveState(physicsClientId=self.client)
        self._saved[state] = self._steps
        return state

    def restore(self, state: int) -> None:
        """Return to a snapshot from `save()` (the clock too)."""
        if state not in self._saved:
            raise KeyError(f"unknown saved state {state}; saved: {sorted(self._saved)}")
        p.restoreState(stateId=state, physicsClientId=self.client)
        self._steps = self._saved[state]

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.client >= 0 and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = -1

    def __enter__(self) -> "Physics":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
