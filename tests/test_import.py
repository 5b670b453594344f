import subprocess
import sys


def test_import_expnet_loads_no_optional_dependency():
    code = (
        "import sys, expnet;"
        "heavy = {'mujoco', 'cv2', 'matplotlib', 'gymnasium', 'networkx', 'typer', 'rich'};"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
