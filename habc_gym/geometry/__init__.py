"""Distance field and hot kernels; the only layer that walks pixels."""

from habc_gym.geometry.distance import ClearanceField

__all__ = ["ClearanceField"]
