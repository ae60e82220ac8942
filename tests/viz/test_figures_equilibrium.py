"""The Or & Rimon figures of viz.figures_equilibrium: named after the paper, written as PNG files of at least
150 dpi, with axis labels and units, and (Fig. 2(a)) no label under a line."""

import matplotlib.image
import numpy as np
import pytest

from tests.figure_checks import MIN_DPI, axes_with_data, captured, lines_through_box, png_dpi  # noqa: F401
from viz import figures_equilibrium
from viz.figures_equilibrium import FIGURES


def test_catalogue_names_the_paper_and_the_figure():
    assert list(FIGURES) == ["or_rimon_fig1a", "or_rimon_fig1b", "or_rimon_fig2a", "or_rimon_fig2b", "or_rimon_fig3",
                             "or_rimon_fig6"]


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_is_a_png_of_at_least_150_dpi_with_labelled_axes(name, tmp_path, captured):
    figures = captured(figures_equilibrium)
    path = FIGURES[name](tmp_path)
    assert path == tmp_path / f"{name}.png" and [p.name for p in tmp_path.iterdir()] == [path.name]
    assert png_dpi(path) >= MIN_DPI
    image = matplotlib.image.imread(path)
    height, width = image.shape[:2]
    assert 600 <= width <= 3000 and 600 <= height <= 3000, image.shape
    assert image.std() > 0.05          # not a blank canvas
    (written, fig), = figures
    assert written == path.name
    for ax in axes_with_data(fig):
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert "[" in label and "]" in label, (name, label)       # a quantity and its unit


def test_fig2a_no_label_lies_under_a_line(tmp_path, captured):
    figures = captured(figures_equilibrium)
    FIGURES["or_rimon_fig2a"](tmp_path)
    (_, fig), = figures
    ax, = axes_with_data(fig)
    labels = {text.get_text(): text for text in ax.texts}
    cones = [t for t in labels if "mathcal{C}" in t]
    assert sorted(cones) == sorted([r"$\mathcal{C}_1$", r"$\mathcal{C}_2$", r"$\mathcal{C}_1^-$", r"$\mathcal{C}_2^-$"])
    for name, text in labels.items():
        crossing = lines_through_box(ax, text)
        if name.startswith("$x_"):
            # a contact's label may touch only the lines that start at that contact (cone edges, its support)
            point = np.array(figures_equilibrium.asymmetric_stance()[int(name[3]) - 1].point)
            crossing = [line for line in crossing if np.min(np.hypot(*(line.get_xydata() - point).T)) > 1e-9]
        assert not crossing, (name, [line.get_xydata()[:2].tolist() for line in crossing])
