"""The fuzzy approximator layer (eqs. 7, 8, 11): Gaussian sets, the factorised basis, networks."""

from .basis import MAX_COUPLED_RULES, Structure, adapt, bases, memberships, outputs, project
from .network import FuzzyNetwork, normalised_memberships
from .universe import PAPER_CENTRES, PAPER_WIDTH, Universe

__all__ = [
    "MAX_COUPLED_RULES",
    "PAPER_CENTRES",
    "PAPER_WIDTH",
    "FuzzyNetwork",
    "Structure",
    "Universe",
    "adapt",
    "bases",
    "memberships",
    "normalised_memberships",
    "outputs",
    "project",
]
