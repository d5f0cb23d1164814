"""The checks of checked mode, one module per area: each takes a facade function's result and
arguments, runs the area's plain-numpy reference (:mod:`shapekit.reference`) when checked mode is
on and the call is within its limit (:data:`shapekit.checked.LIMITS`), compares the two and
returns the result. The facade functions end by handing their result to their check."""
