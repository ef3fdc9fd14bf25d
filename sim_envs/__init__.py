"""MuJoCo environments of the paper (pure gymnasium, no LeRobot).

Importing this package registers the gym ids (LeRobot's forkserver eval workers rely on that):
`sim_envs/Button2D-v0`, `sim_envs/ButtonPanel-v0`, `sim_envs/PegInsertion-v0`. In a process that has not
imported it, `gym.make("sim_envs:sim_envs/Button2D-v0")` imports it first. See README.md for the interface.
"""

import os

# Offscreen MuJoCo rendering through EGL (osmesa and glfw do not work on headless CI machines).
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
# Mesa llvmpipe: rasterise in the calling thread. For 160x120 frames its worker threads cost more than they
# save (measured 0.99 -> 0.41 ms per RGB-D frame on 2 cores) and they oversubscribe parallel eval workers.
os.environ.setdefault("LP_NUM_THREADS", "0")

from gymnasium.envs.registration import register, registry  # noqa: E402

from sim_envs.goals import GOAL_SETS, goal_name, parse_goal, resolve_goals  # noqa: E402

ENV_IDS = {
    "sim_envs/Button2D-v0": ("sim_envs.button2d:Button2DEnv", 100),
    "sim_envs/ButtonPanel-v0": ("sim_envs.button_panel:ButtonPanelEnv", 100),
    "sim_envs/PegInsertion-v0": ("sim_envs.peg_insertion:PegInsertionEnv", 100),
}

# Short names used on the command line and in LeRobot env types (`paramskill_<name>`).
ENV_NAMES = {
    "button2d": "sim_envs/Button2D-v0",
    "button": "sim_envs/ButtonPanel-v0",
    "peg": "sim_envs/PegInsertion-v0",
}

for _env_id, (_entry_point, _max_steps) in ENV_IDS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, max_episode_steps=_max_steps)

__all__ = ["ENV_IDS", "ENV_NAMES", "GOAL_SETS", "goal_name", "parse_goal", "resolve_goals"]
