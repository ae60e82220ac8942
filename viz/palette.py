"""The one palette of climb's pictures: every drawing has its colour here, and the rerun view, the plan figure
and Fig. 10 take it from here, so a colour means the same thing in each (tests/viz/test_palette.py reads the
colours back from a recording and from the figures' artists).

What a user must tell apart uses the Okabe-Ito colour-blind-safe palette (Okabe & Ito, "Color Universal
Design", 2008): the legs orange, sky blue and bluish green; the robust region blue, the stable region reddish
purple, the sliding cone vermillion, the frictional strip olive; the COM black, a filled disc, and the
base a grey hollow square. A region is filled with its colour at `FILL_ALPHA` (the frictional strip, which holds
the others, at `STRIP_ALPHA`) and outlined in it.
"""

import numpy as np

ORANGE, SKY_BLUE, BLUISH_GREEN = (230, 159, 0), (86, 180, 233), (0, 158, 115)
BLUE, VERMILLION, REDDISH_PURPLE, BLACK = (0, 114, 178), (213, 94, 0), (204, 121, 167), (0, 0, 0)

LEG_COLORS = (ORANGE, SKY_BLUE, BLUISH_GREEN)     # legs 0, 1, 2, as RGB 0-255
ROBUST_COLOR = BLUE                 # robust region (Or & Rimon Thm. 2)
STRIP_COLOR = (160, 160, 0)         # nominal frictional strip (Thm. 1): olive, a yellow dark enough to outline
STABLE_COLOR = REDDISH_PURPLE       # stable region (Rimon et al. Sec. V)
SLIDING_CONE_COLOR = VERMILLION     # bounded-sliding cone (Lemma 6.2)
FRICTION_CONE_COLOR = (150, 150, 150)
FORCE_COLOR = (160, 30, 40)         # nominal contact forces (crimson arrows)
COM_COLOR = BLACK
BASE_COLOR = (90, 90, 90)
FILL_ALPHA = 0.25                   # opacity of a region's fill (its outline is opaque)
STRIP_ALPHA = 0.1                   # the strip's: it holds the robust region, whose hue must show through it
GROUND_COLOR = (232, 226, 216)      # the solid ground under the terrain line
TEXT_COLOR = (40, 40, 40)           # labels that must read on rerun's light label boxes
MU_RANGE = (0.0, 1.0)               # the friction range the terrain colours span (beyond: the end colour)
# the terrain's colour at mu = 0, 0.5 and 1: ice blue, sand, dark earth; darker with more grip, and a change of
# hue on the way, so that 0.5 and 0.7 differ by more than a shade of grey
FRICTION_STOPS = ((0.0, (170, 215, 240)), (0.5, (195, 160, 100)), (1.0, (90, 55, 30)))


def friction_color(mu):
    """RGB of a terrain segment of friction ``mu``: linear between `FRICTION_STOPS`, the end colours beyond."""
    at = [m for m, _ in FRICTION_STOPS]
    return tuple(int(round(float(np.interp(mu, at, channel)))) for channel in zip(*(rgb for _, rgb in FRICTION_STOPS)))


def shade(rgb, factor=0.62):
    """``rgb`` darkened towards black: a label in a leg's hue that reads on a light background."""
    return tuple(int(round(c * factor)) for c in rgb)


def to_hex(rgb):
    """``(r, g, b)`` in 0-255 as matplotlib's ``#RRGGBB``."""
    return "#" + "".join(f"{c:02X}" for c in rgb)


def to_mpl(rgb, alpha=1.0):
    """``(r, g, b)`` in 0-255 as a matplotlib RGBA tuple in 0-1."""
    return (*(c / 255 for c in rgb), alpha)


LEG_HEX = tuple(map(to_hex, LEG_COLORS))


def leg_hex(leg):
    """The colour of leg ``leg`` (legs beyond three reuse the palette)."""
    return LEG_HEX[leg % len(LEG_HEX)]
