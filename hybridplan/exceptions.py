"""Exception types raised by hybridplan.

Every error that comes from bad input derives from :class:`HybridPlanError`
(itself a :class:`ValueError`), so callers can catch the whole family at once
or one kind in particular.
"""


class HybridPlanError(ValueError):
    """Base class of every error hybridplan raises for bad input."""


class MapError(HybridPlanError):
    """A map or scene file is malformed, or a grid array is unusable."""


class ParameterError(HybridPlanError):
    """A planner or map parameter is out of range (negative radius, zero step, ...)."""


class SceneError(MapError, ParameterError):
    """A scene description (YAML) has a missing, unknown or invalid key or value."""


class InvalidEndpointError(HybridPlanError):
    """A start or goal lies off the map or inside an obstacle."""


class HybridPlanWarning(UserWarning):
    """Something was skipped or repaired, and the result is still sound (a corrupt journal line, ...)."""


class MissingDependencyError(HybridPlanError, ImportError):
    """An optional part was used without its extra (``pip install 'hybridplan[ompl]'``)."""
