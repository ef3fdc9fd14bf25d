import os

# Offscreen MuJoCo rendering through EGL (osmesa and glfw do not work on headless CI machines).
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
# Tests never reach the Hub.
os.environ.setdefault("HF_HUB_OFFLINE", "1")
