"""Entry point imported by LeRobot's `register_third_party_plugins()`.

Importing this module registers everything ParamSkill adds to LeRobot: the `paramskill` policy type, its
NovoGrad optimizer preset and the `paramskill_*` env types.
"""

import lerobot_paramskill  # noqa: F401  (import registers the config classes)
