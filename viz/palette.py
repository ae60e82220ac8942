"""Colours shared by the figures and the rerun view.

The legs use the Okabe-Ito colour-blind-safe palette (Okabe & Ito, "Color Universal Design", 2008):
blue, vermillion and bluish green stay distinct under the common colour-vision deficiencies, and
none of them is the reddish purple of the COM or the yellow of the robust region.
"""

LEG_HEX = ("#0072B2", "#D55E00", "#009E73")      # legs 0, 1, 2
LEG_COLORS = tuple(tuple(int(h[i:i + 2], 16) for i in (1, 3, 5)) for h in LEG_HEX)   # the same as RGB 0-255
COM_HEX = "#CC79A7"          # Okabe-Ito reddish purple
ROBUST_HEX = "#F0E442"       # Okabe-Ito yellow: the robust region's fill
ROBUST_EDGE_HEX = "#8C8200"  # the same hue, dark enough for its outline
BASE_HEX = "#333333"


def leg_hex(leg):
    """The colour of leg ``leg`` (legs beyond three reuse the palette)."""
    return LEG_HEX[leg % len(LEG_HEX)]
