"""The Rimon et al. figures of viz.figures_stability: named after the paper, written as PNG files of at least
150 dpi, every panel with axis labels and units."""

import matplotlib.image as mpimg
import pytest

from tests.figure_checks import MIN_DPI, axes_with_data, captured, png_dpi  # noqa: F401
from viz import figures_stability
from viz.figures_stability import FIGURES


def test_catalogue_names_the_paper_and_the_figure():
    assert list(FIGURES) == ["rimon_fig5", "rimon_fig7", "rimon_fig8a", "rimon_fig8b", "rimon_fig9"]


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_is_a_png_of_at_least_150_dpi_with_labelled_axes(name, tmp_path, captured):
    figures = captured(figures_stability)
    path = FIGURES[name](tmp_path)
    assert path == tmp_path / f"{name}.png" and [p.name for p in tmp_path.iterdir()] == [path.name]
    assert png_dpi(path) >= MIN_DPI
    image = mpimg.imread(path)
    assert image.ndim == 3 and image.shape[0] > 600 and image.shape[1] > 600
    assert image[..., :3].std() > 0.01          # not a blank canvas
    (_, fig), = figures
    panels = axes_with_data(fig)
    assert len(panels) == (6 if name == "rimon_fig5" else 1)
    for ax in panels:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert "[" in label and "]" in label, (name, ax.get_title(), label)    # a quantity and its unit
