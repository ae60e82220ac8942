"""Colours shared by the figures and the rerun view.

Everything a user must tell apart uses the Okabe-Ito colour-blind-safe palette (Okabe & Ito, "Color
Universal Design", 2008). The legs are orange, sky blue and bluish green in the viewer, the plan figure
and Fig. 10 alike; the viewer's regions take the palette's other hues (blue, vermillion, reddish purple),
and so do Fig. 10's (E^S reddish purple, the sliding cone vermillion, the COM black, as in the viewer). The
plan figure's COM is the reddish purple and its robust region the yellow.
"""

ORANGE, SKY_BLUE, BLUISH_GREEN, YELLOW = (230, 159, 0), (86, 180, 233), (0, 158, 115), (240, 228, 66)
BLUE, VERMILLION, REDDISH_PURPLE, BLACK = (0, 114, 178), (213, 94, 0), (204, 121, 167), (0, 0, 0)

LEG_COLORS = (ORANGE, SKY_BLUE, BLUISH_GREEN)     # legs 0, 1, 2, as RGB 0-255
BASE_COLOR = (52, 73, 94)
ICE, GRIP = (120, 190, 235), (110, 80, 50)      # the terrain's colour at mu = 0 and at mu >= 1


def friction_color(mu):
    """RGB of a terrain segment: pale blue for ice (mu = 0) to brown for mu >= 1."""
    t = min(max(mu, 0.0), 1.0)
    return tuple(int(round(ice + t * (grip - ice))) for ice, grip in zip(ICE, GRIP))


def to_hex(rgb):
    """``(r, g, b)`` in 0-255 as matplotlib's ``#RRGGBB``."""
    return "#" + "".join(f"{c:02X}" for c in rgb)


LEG_HEX = tuple(map(to_hex, LEG_COLORS))
COM_HEX = to_hex(REDDISH_PURPLE)
ROBUST_HEX = to_hex(YELLOW)  # the figures' robust region fill
ROBUST_EDGE_HEX = "#8C8200"  # the same hue, dark enough for its outline
BASE_HEX = "#333333"


def leg_hex(leg):
    """The colour of leg ``leg`` (legs beyond three reuse the palette)."""
    return LEG_HEX[leg % len(LEG_HEX)]
