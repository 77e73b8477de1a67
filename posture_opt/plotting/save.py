"""Saving a Figure as PNG (and, when asked, SVG) so that a re-run rewrites identical bytes.

One format by default: PNG. Measured on the 28 figures of ``posture-opt reproduce`` (2026-12,
matplotlib 3.11, best of 2 in CPU time): PNG alone 8.6 s, SVG alone 8.1 s, both 13.4 s (the PNG
save lays the figure out, the SVG after it only draws). Writing one format is what saves the time;
which one hardly matters (SVG is 5 % cheaper, inside the machine's noise), so PNG is the one kept,
because everything else needs a raster: the self-contained report.html embeds each figure as a
base64 data URI (PNG files are 11 % smaller than the SVGs, 3.1 against 3.5 MB, and a data URI adds a
third), the GIF's frames and the index's case-3 thumbnail are rasters, and the trajectory report
looks its figures up as PNG. SVG stays an option for a vector copy beside each PNG:
``--formats png,svg`` (reproduce, compare), or ``figure_formats(("png", "svg"))`` around the calls.

The formats in force are a context variable (``figure_formats``): the commands set it once around
a run (a spawned worker process sets it again, ``set_formats``), so that the writers deep inside
(the trajectory package's figures, the statics section) follow it without a parameter through
every layer. Outside any ``figure_formats`` block ``save_figure`` writes both, as it always did.

matplotlib's SVG writer stamps ``<dc:date>`` (the time of the save) into the metadata and
derives element ids (clip paths, glyphs) from a random salt; ``metadata={"Date": None}`` drops
the date and ``svg.hashsalt`` = the file's stem fixes the ids, so regenerated reports diff only
where a figure really changed. The PNG writer adds no date.
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

FORMATS = ("png", "svg")  # every format save_figure writes, in the order written
DEFAULT_FORMATS = ("png",)  # the commands' default (reproduce, compare --formats): the reason above
_FORMATS: ContextVar[tuple[str, ...]] = ContextVar("figure_formats", default=FORMATS)


def parse_formats(text: str) -> tuple[str, ...]:
    """'png,svg' -> ('png', 'svg') in FORMATS order; ValueError unless a list of known formats holding png."""
    asked = {s.strip().lower() for s in str(text).split(",") if s.strip()}
    unknown = sorted(asked - set(FORMATS))
    if unknown or "png" not in asked:
        raise ValueError(f"a comma-separated list of {', '.join(FORMATS)} that includes png (the HTML embeds the "
                         f"PNG), e.g. png or png,svg; got {text!r}")
    return tuple(f for f in FORMATS if f in asked)


def current_formats() -> tuple[str, ...]:
    """The formats save_figure writes here: those of the innermost ``figure_formats`` block."""
    return _FORMATS.get()


def set_formats(formats) -> None:
    """From now on in this thread (a worker process's initializer), save_figure writes ``formats``."""
    _FORMATS.set(parse_formats(formats if isinstance(formats, str) else ",".join(formats)))


@contextmanager
def figure_formats(formats):
    """Within the block, save_figure writes ``formats`` (a sequence or 'png,svg'; None: no change)."""
    if formats is None:
        yield current_formats()
        return
    chosen = parse_formats(formats if isinstance(formats, str) else ",".join(formats))
    token = _FORMATS.set(chosen)
    try:
        yield chosen
    finally:
        _FORMATS.reset(token)


def write_png(fig: Figure, path, dpi: int) -> None:
    """fig as an RGB PNG at ``dpi``, drawn ONCE: its layout engine runs in that one draw.

    What ``fig.savefig(path, dpi=dpi)`` writes, for less: savefig draws a figure with a layout
    engine twice (a draw without rendering to settle the layout, then the real one, which runs the
    engine again), and stores the alpha channel of an opaque figure. Measured on three of the case
    report's figures (2026-12, matplotlib 3.11, best of 3): 11-30 % less CPU, files 10-11 % smaller,
    every pixel the same as savefig's (tests/test_side_view.py checks it). The PNG holds matplotlib's
    Software tag and the dpi, as savefig's; no date, so a re-run writes the same bytes.
    """
    from PIL import Image, PngImagePlugin

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)  # any backend: Agg
    old_dpi = fig.dpi
    fig.set_dpi(dpi)
    try:
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        info = PngImagePlugin.PngInfo()
        info.add_text("Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/")
        Image.fromarray(np.ascontiguousarray(rgba[..., :3])).save(path, format="png", dpi=(dpi, dpi), pnginfo=info)
    finally:
        fig.set_dpi(old_dpi)  # as savefig leaves it (an SVG after the PNG is written at the figure's dpi)


def save_figure(fig: Figure, folder, stem: str, dpi: int = 110, formats=None) -> list[Path]:
    """Write <folder>/<stem>.png (``dpi``) and, when SVG is among the formats, <folder>/<stem>.svg;
    returns the paths written. formats: None for ``current_formats()``.

    ``stem`` may hold sub-folders ("figures/posture"); they are created. The layout is settled by
    the PNG save and then frozen, so an SVG has the same layout and is not solved again.
    """
    formats = current_formats() if formats is None else parse_formats(",".join(formats))
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)  # draw with Agg whatever backend the user runs: no backend switch
    folder = Path(folder)
    (folder / stem).parent.mkdir(parents=True, exist_ok=True)
    paths = [folder / f"{stem}.png"]
    write_png(fig, paths[0], dpi)
    if "svg" in formats:
        paths.append(folder / f"{stem}.svg")
        fig.set_layout_engine("none")
        with matplotlib.rc_context({"svg.hashsalt": stem}):
            fig.savefig(paths[1], metadata={"Date": None})
    return paths
