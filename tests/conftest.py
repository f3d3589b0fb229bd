"""Session-wide test setup, loaded before any test module imports MuJoCo."""

import os

# MuJoCo picks its GL backend when first imported: headless machines render offscreen through EGL.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"


# ------------------------------------------------------------------ figures (fixture ``check_figure_rules``)
# What every pawjump figure must show: a one-line caption, a legend entry per curve, a unit on every axis.
# ``check_figure(fig)`` inspects a matplotlib Figure as a reader would: each visible panel's data curves
# (lines of more than two points, scatter sets, bar sets) are each in that panel's legend (or share the
# colour, line style and marker of one that is), and both axis labels end with a unit in parentheses (a
# categorical axis, names on its ticks, needs only a label; an x-axis shared with a labelled panel counts as labelled).
import re  # noqa: E402

import pytest  # noqa: E402

UNIT = re.compile(r"\([^()]+\)\s*$")


def _style(line) -> tuple:
    return (line.get_color(), line.get_linestyle(), line.get_marker())


def _curves(ax) -> tuple[list, list, list]:
    from matplotlib.collections import PathCollection
    from matplotlib.container import BarContainer

    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    scatters = [c for c in ax.collections if isinstance(c, PathCollection)]
    bars = [c for c in ax.containers if isinstance(c, BarContainer)]
    return lines, scatters, bars


def _labelled(artist) -> bool:
    return not str(artist.get_label()).startswith("_")


def check_axes_legend(ax) -> int:
    """Every data curve of ``ax`` is in its legend; returns the number of curves."""
    lines, scatters, bars = _curves(ax)
    n = len(lines) + len(scatters) + len(bars)
    if n == 0:
        return 0
    legend = ax.get_legend()
    assert legend is not None, f"panel {ax.get_title()!r}: {n} curves and no legend"
    entries = {t.get_text() for t in legend.get_texts()}
    styles = {_style(ln) for ln in lines if _labelled(ln) and ln.get_label() in entries}
    for ln in lines:
        assert (_labelled(ln) and ln.get_label() in entries) or _style(ln) in styles, \
            f"panel {ax.get_title()!r}: a curve {_style(ln)} is not in the legend {sorted(entries)}"
    for artist in scatters + bars:
        assert _labelled(artist) and artist.get_label() in entries, \
            f"panel {ax.get_title()!r}: {artist.get_label()!r} is not in the legend {sorted(entries)}"
    return n


def _categorical(axis) -> bool:
    return any(re.search(r"[A-Za-z$]", t.get_text()) for t in axis.get_ticklabels())


def _x_label_of_shared(ax) -> str:
    labels = [a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax) if a.get_visible()]
    return next((label for label in labels if label), "")


def check_figure(fig) -> int:
    """Assert the figure rules (see the module docstring); returns the number of curves checked."""
    from pawjump.viz.captions import caption_of

    caption = caption_of(fig)
    assert caption and "\n" not in caption, f"caption {caption!r}: needs exactly one line"
    total = 0
    for ax in [a for a in fig.axes if a.get_visible()]:
        total += check_axes_legend(ax)
        xlabel = ax.get_xlabel() or _x_label_of_shared(ax)
        for which, label in (("x", xlabel), ("y", ax.get_ylabel())):
            assert label, f"panel {ax.get_title()!r}: no {which} label"
            if not _categorical(getattr(ax, f"{which}axis")):   # names on the ticks: a category, no unit
                assert UNIT.search(label), f"panel {ax.get_title()!r}: {which} label {label!r} has no unit"
    return total


@pytest.fixture
def check_figure_rules():
    """The figure checker: ``check_figure_rules(fig)`` asserts the rules and returns the number of curves."""
    return check_figure
