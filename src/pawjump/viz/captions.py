"""One caption line per figure: drawn under the figure, read back by the command line and the report.

Every figure writer of pawjump builds a ``matplotlib.figure.Figure``, gives it its caption with
:func:`set_caption` and writes it with :func:`save_figure`, which returns a :class:`WrittenFile` (path
and caption) that the command line prints as ``wrote PATH: CAPTION``. The caption is a text artist of the
figure (gid :data:`CAPTION_GID`), so a figure object carries its own caption and :func:`caption_of`
reads it back (the HTML report shows it under the picture and leaves it out of the picture).
"""

from __future__ import annotations

import base64
import io
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

from pawjump.files import atomic_path

if TYPE_CHECKING:
    from matplotlib.figure import Figure

CAPTION_GID = "pawjump-caption"
CAPTION_FONT_SIZE = 8


@dataclass(frozen=True)
class WrittenFile:
    """A file written (a figure, or a table beside one) and its one-line caption."""

    path: Path
    caption: str

    def line(self) -> str:
        """What the command line prints for it: ``wrote PATH: CAPTION``."""
        return f"wrote {self.path}: {self.caption}"


OWN_PARAMETERS = "own parameters"   # what a figure's title says of jump parameters that are no preset


def preset_label(params) -> str:
    """The name of the jump-parameter preset (``pawjump.parameters.PRESETS``) equal to ``params``, else
    :data:`OWN_PARAMETERS`."""
    from pawjump.parameters import PRESETS

    return next((name for name, preset in PRESETS.items() if preset == params), OWN_PARAMETERS)


def subject(robot: str | None, preset: str | None) -> str:
    """What a figure shows, for its title: ``"PAW, physical-wide"`` (the robot's name and the preset's)."""
    parts = [p for p in (robot, preset) if p]
    return ", ".join(parts)


def titled(title: str, robot: str | None, preset: str | None) -> str:
    """``title`` naming the robot and preset it shows: ``"Hip angles (PAW, physical-wide)"``."""
    what = subject(robot, preset)
    return f"{title} ({what})" if what else title


def set_caption(fig: "Figure", text: str) -> "Figure":
    """Give ``fig`` its caption (one line of text, drawn centred under the figure); returns ``fig``."""
    text = " ".join(text.split())
    if not text:
        raise ValueError("caption: must not be empty")
    for old in [t for t in fig.texts if t.get_gid() == CAPTION_GID]:
        old.remove()
    fig.text(0.5, 0.0, text, ha="center", va="top", fontsize=CAPTION_FONT_SIZE, wrap=True, gid=CAPTION_GID)
    return fig


def caption_of(fig: "Figure") -> str:
    """The caption :func:`set_caption` gave ``fig`` ("" when it has none)."""
    for t in fig.texts:
        if t.get_gid() == CAPTION_GID:
            return t.get_text()
    return ""


@contextmanager
def _caption_hidden(fig: "Figure") -> Iterator[None]:
    texts = [t for t in fig.texts if t.get_gid() == CAPTION_GID]
    for t in texts:
        t.set_visible(False)
    try:
        yield
    finally:
        for t in texts:
            t.set_visible(True)


def save_figure(fig: "Figure", path: str | Path, *, dpi: int = 110) -> WrittenFile:
    """Write ``fig`` (caption included; the bounding box grows to hold it) to ``path``, making its folder."""
    caption = caption_of(fig)
    if not caption:
        raise ValueError(f"{path}: a figure needs a caption (pawjump.viz.captions.set_caption) before it is written")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:   # a full disk leaves the old figure or none, never half a PNG
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    return WrittenFile(path, caption)


def png_base64(fig: "Figure", *, dpi: int = 100, with_caption: bool = False) -> str:
    """``fig`` as a base64 PNG (for a data: URL); the caption left out unless ``with_caption``."""
    buf = io.BytesIO()
    if with_caption:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    else:
        with _caption_hidden(fig):
            fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def new_figure(nrows: int = 1, ncols: int = 1, *, size: tuple[float, float] = (7.0, 4.0), sharex: bool = False,
               squeeze: bool = True):
    """A pyplot-free ``Figure`` (constrained layout) and its axes: no global figure state to close."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(nrows, ncols, sharex=sharex, squeeze=squeeze)
