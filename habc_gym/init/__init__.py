"""Initial population: RRT* runs (paper Section 4.1) and the scout phase's best-of-k restart."""

from habc_gym.init.population import best_of, grow_population, initial_population
from habc_gym.init.rrt_star import RRTStar

__all__ = ["RRTStar", "best_of", "grow_population", "initial_population"]
