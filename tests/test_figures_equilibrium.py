"""Every Or & Rimon figure of viz.figures_equilibrium is written as a readable PNG of sensible size."""

import matplotlib.image
import pytest

from viz.figures_equilibrium import FIGURES


def test_catalogue_names_the_papers_figures():
    assert set(FIGURES) == {"fig1a", "fig1b", "fig2a", "fig2b", "fig3", "fig6"}


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_is_a_valid_png(name, tmp_path):
    path = FIGURES[name](tmp_path)
    assert path == tmp_path / f"{name}.png" and path.exists()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = matplotlib.image.imread(path)
    height, width = image.shape[:2]
    assert 300 <= width <= 3000 and 300 <= height <= 3000, image.shape
    assert image.std() > 0.05          # not a blank canvas
