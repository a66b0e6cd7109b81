"""Pretouch-assisted grasp planning (thesis 4.2).

- :func:`fit_ellipse`, :class:`Ellipse`, :func:`complete_depth` -- direct least-squares
  ellipse fit of a footprint, and its completion along the view
"""

from .ellipse import Ellipse, complete_depth, fit_ellipse

__all__ = ["Ellipse", "complete_depth", "fit_ellipse"]
