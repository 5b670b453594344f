from __future__ import annotations

import os

# The tests never open a window; MuJoCo's optional renderer, when asked for, renders off-screen.
os.environ.setdefault("MUJOCO_GL", "egl")
