"""Studies of the planar hopper (seeds/001 Sec. VI-D); importing this package registers them.

=============  ===============  ==========================================
module         id               reproduces (seeds/001)
=============  ===============  ==========================================
``tracking``   hopper-tracking  Sec. VI-D, Appendix, Figs. 23-26
=============  ===============  ==========================================
"""

from .tracking import hopper_tracking

__all__ = ["hopper_tracking"]
