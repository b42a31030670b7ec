"""Studies of the planar hopper (registered on import)."""
