"""What every picture shares: the formats and renderers, choosing between Graphviz and matplotlib, DOT quoting, and
the boxes, legends and text geometry of the matplotlib drawings.

The pictures themselves are :mod:`executive.display` (the behaviour tree), :mod:`executive.esec_picture` (the
ESEC state graph) and :mod:`executive.timeline` (a run). Each gives :func:`write_picture` a function returning its
DOT source and one returning its matplotlib figure; the file's extension picks the format::

    write_picture("tree.png", lambda: dot_source, lambda: figure, renderer="auto") -> Rendered(path, renderer)

Matplotlib is used through :class:`matplotlib.figure.Figure` only (no pyplot, no global backend switch).
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from executive.problems import shorten

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FORMATS = ("png", "svg", "dot")
RENDERERS = ("auto", "graphviz", "matplotlib")

STATUS_COLOURS: Mapping[str, str] = {
    "RUNNING": "#f9d56e",
    "SUCCESS": "#8fd694",
    "FAILURE": "#f28b82",
    "INVALID": "#e6e6e6",
}
"""Fill colour per py_trees status; INVALID is a node not ticked at that time."""

FONT = "DejaVu Sans"
# Box geometry for the matplotlib drawings, in inches (the axes span the figure 1:1, so a data unit is an inch).
FONT_SIZE = 9.0
CHAR_W = FONT_SIZE * 0.62 / 72
LINE_H = FONT_SIZE * 1.45 / 72
PAD = 0.12


def has_graphviz() -> bool:
    """Whether Graphviz's ``dot`` is on the PATH."""
    return shutil.which("dot") is not None


def picture_format(path: str | Path, allowed: Sequence[str] = FORMATS) -> str:
    """The format named by the file's extension; ``ValueError`` naming the allowed ones otherwise."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in allowed:
        shown = ", ".join(f".{a}" for a in allowed)
        found = f"'.{suffix}'" if suffix else "no extension"
        raise ValueError(f"cannot tell the picture format of {path}: expected a file name ending in {shown}, "
                         f"found {found}")
    return suffix


@dataclass(frozen=True)
class Rendered:
    """A picture written: where, and by what (``graphviz``, ``matplotlib`` or ``dot-source``)."""

    path: Path
    renderer: str

    def __str__(self) -> str:
        return f"{self.path} (drawn with {self.renderer})"


def short(value: Any, width: int = 24) -> str:
    """``value`` as text (``repr`` unless a string), cut to ``width`` characters with an ellipsis."""
    return shorten(value if isinstance(value, str) else repr(value), width, "…")


def dot_quote(text: str) -> str:
    """``text`` as a quoted DOT string (backslashes, quotes and newlines escaped)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


# --------------------------------------------------------------------------------------- matplotlib drawing


def box_size(lines: Sequence[str]) -> tuple[float, float]:
    """Width and height in inches of a box holding ``lines``."""
    width = max((len(x) for x in lines), default=1) * CHAR_W + 2 * PAD
    return max(width, 0.7), len(lines) * LINE_H + 2 * PAD


def new_figure(width: float, height: float) -> tuple[Figure, Axes]:
    """A figure ``width`` × ``height`` inches whose axes span it with one data unit per inch, y pointing down."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.axis("off")
    return fig, ax


def draw_box(ax: Axes, x: float, y: float, w: float, h: float, title: str, body: Sequence[str], fill: str,
             edge: str = "#444444", lw: float = 1.0, style: str = "round,pad=0,rounding_size=0.08",
             linestyle: str = "-") -> None:
    """A box centred at (x, y) with a bold title line and the ``body`` lines under it."""
    from matplotlib.patches import FancyBboxPatch

    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle=style, facecolor=fill, edgecolor=edge,
                                linewidth=lw, linestyle=linestyle, zorder=2))
    top = y - h / 2 + PAD
    ax.text(x, top, title, ha="center", va="top", fontsize=FONT_SIZE, fontweight="bold", family=FONT, zorder=3)
    if body:
        ax.text(x, top + LINE_H, "\n".join(body), ha="center", va="top", fontsize=FONT_SIZE - 0.5,
                family=FONT, zorder=3, linespacing=1.3)


def legend(ax: Axes, x: float, y: float, items: Sequence[tuple[str, str]], title: str) -> None:
    """A one-line legend at (x, y): ``title`` then a colour swatch and its label per item."""
    from matplotlib.patches import Rectangle

    ax.text(x, y, title, fontsize=FONT_SIZE, fontweight="bold", va="center", family=FONT)
    cursor = x + len(title) * CHAR_W + 0.2
    for label, colour in items:
        ax.add_patch(Rectangle((cursor, y - 0.08), 0.25, 0.16, facecolor=colour, edgecolor="#444444", lw=0.8))
        ax.text(cursor + 0.32, y, label, fontsize=FONT_SIZE - 0.5, va="center", family=FONT)
        cursor += 0.32 + len(label) * CHAR_W + 0.3


# -------------------------------------------------------------------------------------------- writing


def writable(path: str | Path, allowed: Sequence[str] = FORMATS) -> tuple[Path, str]:
    """The target and its format; ``ValueError`` for an extension not in ``allowed``, ``FileNotFoundError`` for a
    missing directory."""
    target = Path(path)
    fmt = picture_format(target, allowed)
    if not target.parent.is_dir():
        raise FileNotFoundError(f"cannot write {target}: no directory {target.parent}")
    return target, fmt


def _run_dot(source: str, path: Path, fmt: str, engine: str = "dot") -> bool:
    """Render DOT source with Graphviz; False (and no file) when it is missing or fails."""
    exe = shutil.which(engine)
    if exe is None:
        return False
    result = subprocess.run([exe, f"-T{fmt}", "-o", str(path)], input=source.encode("utf-8"),
                            capture_output=True, check=False, timeout=60)
    return result.returncode == 0 and path.is_file() and path.stat().st_size > 0


def write_picture(path: str | Path, dot_source: Callable[[], str], figure: Callable[[], Figure],
                  renderer: str, engine: str = "dot") -> Rendered:
    """Write a picture that has both back-ends to ``path`` (.png, .svg or .dot). ``.dot`` writes ``dot_source()``;
    otherwise ``renderer`` ``auto`` uses Graphviz when installed and matplotlib (``figure()``) when not,
    ``graphviz`` insists on it, ``matplotlib`` never tries it."""
    if renderer not in RENDERERS:
        raise ValueError(f"unknown renderer {renderer!r}; expected one of {', '.join(RENDERERS)}")
    target, fmt = writable(path)
    if fmt == "dot":
        target.write_text(dot_source(), encoding="utf-8")
        return Rendered(target, "dot-source")
    if renderer == "graphviz" and not has_graphviz():
        raise FileNotFoundError("Graphviz's 'dot' is not installed (apt-get install graphviz); "
                                "use --renderer matplotlib or auto")
    if renderer in ("auto", "graphviz") and has_graphviz() and _run_dot(dot_source(), target, fmt, engine):
        return Rendered(target, "graphviz")
    fig = figure()
    fig.savefig(target, format=fmt)
    return Rendered(target, "matplotlib")
