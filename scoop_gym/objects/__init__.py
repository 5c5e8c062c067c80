"""Objects to grasp: specifications, object sets (built-in and YAML), and what their bodies are on either engine.

- :mod:`~scoop_gym.objects.spec`: :class:`ObjectSpec`, one object in its resting frame, validated.
- :mod:`~scoop_gym.objects.sets`: YAML sets, the built-in ``training`` and ``design`` sets,
  :func:`resolve_objects`.
- :mod:`~scoop_gym.objects.body`: a body's inertial frame, friction lengths and colour, :func:`object_mesh`
  (the engines build the bodies: ``scoop_gym.sim.bullet.bodies``, ``scoop_gym.sim.mujoco.model``).
- :mod:`~scoop_gym.objects.geometry`: procedural and file meshes; :mod:`~scoop_gym.objects.decomposition`:
  the cached V-HACD decomposition of concave shapes.
"""

from scoop_gym.objects.body import ROLLING_FRICTION, SPINNING_FRICTION, object_mesh
from scoop_gym.objects.decomposition import CACHE_ENV, VHACD_PARAMS, default_cache_dir
from scoop_gym.objects.sets import (
    BUILTIN_SET_NAMES,
    DEFAULT_MESH_MASS,
    builtin_objects,
    builtin_sets,
    get_object,
    load_object_set,
    resolve_objects,
    save_object_set,
)
from scoop_gym.objects.spec import (
    FRICTION_RANGE,
    LENGTH_RANGE,
    MASS_RANGE,
    SHAPES,
    ObjectSpec,
)

__all__ = [
    "BUILTIN_SET_NAMES",
    "CACHE_ENV",
    "DEFAULT_MESH_MASS",
    "FRICTION_RANGE",
    "LENGTH_RANGE",
    "MASS_RANGE",
    "ROLLING_FRICTION",
    "SHAPES",
    "SPINNING_FRICTION",
    "VHACD_PARAMS",
    "ObjectSpec",
    "builtin_objects",
    "builtin_sets",
    "default_cache_dir",
    "get_object",
    "load_object_set",
    "object_mesh",
    "resolve_objects",
    "save_object_set",
]
