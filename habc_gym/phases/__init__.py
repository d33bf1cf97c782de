"""The three bee phases of Algorithm 1, one module each: employed, onlooker, scout."""

from habc_gym.phases.base import Phase, PhaseContext
from habc_gym.phases.employed import GeneticEmployed
from habc_gym.phases.onlooker import ObjectiveGuidedOnlooker
from habc_gym.phases.scout import DualRestartScout

__all__ = ["DualRestartScout", "GeneticEmployed", "ObjectiveGuidedOnlooker", "Phase", "PhaseContext"]
