"""Initial population: RRT* runs (paper Section 4.1); the scout phase's best-of-k restart and its
roadmap alternative."""

from habc_gym.init.population import best_of, best_of_counted, grow_population
from habc_gym.init.roadmap import Roadmap, RoadmapRestart
from habc_gym.init.rrt_star import RRTStar
from habc_gym.init.sources import RRTRuns, Sources

__all__ = ["RRTRuns", "RRTStar", "Roadmap", "RoadmapRestart", "Sources", "best_of", "best_of_counted",
           "grow_population"]
