"""climb's physics: frictional equilibrium regions (Or & Rimon) and stance stability (Rimon et al.).

Numbers in, numbers out, plus CasADi symbolic twins for the planner. Nothing here
imports `planner` or `viz`.
"""

from .contact import Contact, Wrench, WrenchBox
from .errors import ClimbError, ModelInputError
from .terrain import Terrain

__all__ = ["ClimbError", "Contact", "ModelInputError", "Terrain", "Wrench", "WrenchBox"]
