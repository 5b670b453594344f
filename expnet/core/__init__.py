"""The Experience Network itself: specs, Eq. 1–8, goals, the behaviour of §3.2.3. numpy only.

Nothing here imports the rest of expnet, OpenCV, MuJoCo or matplotlib (an import-linter contract
in pyproject.toml keeps it so).
"""
