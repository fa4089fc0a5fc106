"""lynxlab.viz.figure_text: the caption and alt text the book makes of a figure."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402

from lynxlab.viz.figure_text import describe  # noqa: E402


def _grid_figure(loc: str) -> Figure:
    fig = Figure(figsize=(6, 6))
    axs = fig.subplots(2, 2)
    for j, row in enumerate(axs):
        row[0].plot([0, 1], [0, 1])
        row[0].set_title(f"joint {j + 1}", loc=loc)
        row[0].set_ylabel("angle [deg]")
        row[1].set_ylabel("voltage [V]")
        row[1].set_xlabel("t [s]")
    return fig


def test_a_left_aligned_title_names_its_panel_like_a_centred_one():
    """A row label drawn as ``set_title(..., loc="left")`` (6.2's figure: a row per joint)
    is the figure's caption and names its panel in the alt text."""
    left, centre = describe(_grid_figure("left")), describe(_grid_figure("center"))
    assert left["title"] == centre["title"] == "joint 1; joint 2"
    assert "joint 2 (y: angle [deg])" in left["description"]
    assert left["description"] == centre["description"]
