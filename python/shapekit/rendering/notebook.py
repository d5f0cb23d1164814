"""Pictures for notebooks: :func:`picture` (PNG bytes of anything shapekit can picture) and :func:`show`."""

from __future__ import annotations

from typing import Any

import numpy as np

from .helpers import _as_mesh
from .images import png_bytes
from .mesh import render_mesh


def picture(item: Any) -> bytes:
    """PNG bytes of anything shapekit can picture: an image array (as :func:`png_bytes`
    takes), a :class:`RenderResult`, a Mesh or ``(vertices, faces)`` pair, a PointCloud or a
    Volume (their notebook pictures: a mesh rendered with the defaults of
    :func:`render_mesh`, a point cloud as shaded splats, a volume as its surface), or any
    object with a ``_repr_png_`` method. TypeError names what it cannot picture."""
    if isinstance(item, np.ndarray):
        return png_bytes(item)
    if isinstance(item, (tuple, list)):
        if len(item) == 2 and np.ndim(item[0]) == 2:
            return png_bytes(render_mesh(_as_mesh(item), samples=2))
        return png_bytes(item)
    make = getattr(item, "_repr_png_", None)
    data = make() if callable(make) else None
    if data is None:
        raise TypeError(
            f"shapekit cannot picture a {type(item).__name__}" + (" (it is empty)" if callable(make) else "")
        )
    return bytes(data)


def show(item: Any, interactive: bool = False) -> Any:
    """Display ``item`` inline in a Jupyter notebook through ``IPython.display``: anything
    :func:`picture` takes (an image, a RenderResult, a Mesh, a PointCloud, a Volume, ...) as a
    picture, or with ``interactive=True`` a mesh, point cloud or volume in the WebGL viewer
    (:func:`shapekit.viewer.view`); returns the display object. Outside IPython (or without it)
    raises RuntimeError saying to use :func:`save_png` or ``Viewer.save``."""
    if interactive:
        from ..viewer import view

        viewer = view(item)
    else:
        data = picture(item)
    instead = "Viewer.save(path)" if interactive else "shapekit.save_png(path, image)"
    try:
        from IPython import get_ipython
        from IPython.display import HTML, Image, display
    except ImportError:
        raise RuntimeError(
            f"shapekit.show needs IPython (a Jupyter notebook); write the picture with {instead} instead"
        ) from None
    # IPython's functions carry no annotations.
    if get_ipython() is None:
        raise RuntimeError(
            "shapekit.show displays inline only inside IPython or a Jupyter notebook; "
            f"write the picture with {instead} instead"
        )
    shown = HTML(viewer._repr_html_()) if interactive else Image(data=data, format="png")
    display(shown)
    return shown
