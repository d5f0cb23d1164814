"""
Particles, flocks, skinning and image warps (shapekit.animate).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['flock_simulate', 'linear_blend_skin', 'particle_accelerations', 'particle_simulate', 'warp_image']
def flock_simulate(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius: typing.SupportsFloat | typing.SupportsIndex, separation_radius: typing.SupportsFloat | typing.SupportsIndex, separation: typing.SupportsFloat | typing.SupportsIndex, alignment: typing.SupportsFloat | typing.SupportsIndex, cohesion: typing.SupportsFloat | typing.SupportsIndex, max_force: typing.SupportsFloat | typing.SupportsIndex, min_speed: typing.SupportsFloat | typing.SupportsIndex, max_speed: typing.SupportsFloat | typing.SupportsIndex, scene: typing.Any, lookahead: typing.SupportsFloat | typing.SupportsIndex, avoidance: typing.SupportsFloat | typing.SupportsIndex, lo: typing.Any, hi: typing.Any, bounds_weight: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, n_steps: typing.SupportsInt | typing.SupportsIndex, record_every: typing.SupportsInt | typing.SupportsIndex, steering_only: bool) -> tuple:
    """
    Boids: (positions, velocities, trajectory), or (steering, None, None).
    """
def linear_blend_skin(rest: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], joints: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], weights: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], matrices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    Linear blend skinning: (n, 3) deformed vertices.
    """
def particle_accelerations(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], masses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], fixed: typing.Any, gravity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], drag: typing.SupportsFloat | typing.SupportsIndex, external: typing.Any, edges: typing.Any, rest: typing.Any, stiffness: typing.Any, damping: typing.Any, centers: typing.Any, strengths: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Accelerations (n, 3) of the particles at their state.
    """
def particle_simulate(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], masses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], fixed: typing.Any, gravity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], drag: typing.SupportsFloat | typing.SupportsIndex, external: typing.Any, edges: typing.Any, rest: typing.Any, stiffness: typing.Any, damping: typing.Any, centers: typing.Any, strengths: typing.Any, integrator: str, dt: typing.SupportsFloat | typing.SupportsIndex, n_steps: typing.SupportsInt | typing.SupportsIndex, scene: typing.Any, restitution: typing.SupportsFloat | typing.SupportsIndex, friction: typing.SupportsFloat | typing.SupportsIndex, offset: typing.SupportsFloat | typing.SupportsIndex, max_bounces: typing.SupportsInt | typing.SupportsIndex, radius: typing.SupportsFloat | typing.SupportsIndex, record_every: typing.SupportsInt | typing.SupportsIndex, record: bool) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], int]:
    """
    Advance the particles: (positions, velocities, trajectory, collisions).
    """
def warp_image(image: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], destination: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], source: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.SupportsFloat | typing.SupportsIndex, b: typing.SupportsFloat | typing.SupportsIndex, p: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
    """
    Beier-Neely warp of an image by line pairs: (height, width, channels) float32.
    """
