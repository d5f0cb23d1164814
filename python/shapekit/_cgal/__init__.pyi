"""
shapekit's CGAL code (GPL-3.0-or-later). Use shapekit.csg and the other facades, not this.
"""
from __future__ import annotations
from . import csg
from . import reconstruction
from . import remeshing
__all__: list[str] = ['csg', 'reconstruction', 'remeshing']
