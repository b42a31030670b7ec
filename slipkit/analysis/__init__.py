"""Analysis on any return map: fixed points, Jacobians (central differences), stability."""

from .fixed_point import FixedPoint, central_step, eigenvalues, find_fixed_point, map_jacobian, scalar_fixed_points

__all__ = ["FixedPoint", "find_fixed_point", "scalar_fixed_points", "map_jacobian", "eigenvalues", "central_step"]
