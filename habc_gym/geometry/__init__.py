"""Distance field and hot kernels; the only layer that walks pixels."""

from habc_gym.geometry.distance import ClearanceField
from habc_gym.geometry.kernels import SAMPLE_STEP
from habc_gym.geometry.model import Geometry

__all__ = ["SAMPLE_STEP", "ClearanceField", "Geometry"]
