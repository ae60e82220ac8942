"""viz.figures_stability: every figure is written and reads back as an image."""

import matplotlib.image as mpimg
import pytest

from viz.figures_stability import FIGURES


def test_figure_names():
    assert {"fig5", "fig7", "fig8a", "fig8b", "fig9"} <= set(FIGURES)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_is_a_valid_png(name, tmp_path):
    path = FIGURES[name](tmp_path)
    assert path.exists() and path.suffix == ".png" and path.parent == tmp_path
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = mpimg.imread(path)
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 300
    assert image[..., :3].std() > 0.01          # not a blank canvas
