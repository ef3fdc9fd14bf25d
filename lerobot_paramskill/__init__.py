"""ParamSkill: the paper's goal-parameterised visuomotor policy as a LeRobot plugin.

Importing this package registers the `paramskill` policy type and the `novograd` optimizer type with
LeRobot's config registries (the modeling and processor modules are found by LeRobot's naming convention
and imported lazily).
"""

from .configuration_paramskill import ParamSkillConfig
from .optim import NovoGradConfig

__all__ = ["NovoGradConfig", "ParamSkillConfig"]

# Environment registrations (`paramskill_*` env types) are imported below.
from . import envs  # noqa: E402,F401
