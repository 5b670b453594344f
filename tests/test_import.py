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


def test_the_core_and_the_robot_protocol_import_without_opencv_mujoco_or_matplotlib():
    """The EN and the seam a real robot implements need none of the simulator's or figures' packages:
    with cv2, mujoco and matplotlib made unimportable, they still import and work."""
    code = (
        "import sys\n"
        "for name in ('cv2', 'mujoco', 'matplotlib'):\n"
        "    sys.modules[name] = None\n"  # import of these now raises ImportError
        "import numpy as np\n"
        "import expnet.core, expnet.robot, expnet.robot.protocol\n"
        "from expnet.core.network import ExperienceNetwork\n"
        "from expnet.core.planning import plan\n"
        "from expnet.core.goals import goal\n"
        "from expnet.robot.protocol import Frame, check_frame\n"
        "net = ExperienceNetwork.pioneer()\n"
        "net.observe({'detected': True, 'x': 10.0, 'y': 10.0, 'haptic': False}, (0.0, 0.0))\n"
        "net.observe({'detected': True, 'x': 10.0, 'y': 200.0, 'haptic': True}, (100.0, 0.0))\n"
        "check_frame(Frame(np.zeros((240, 320, 3), np.uint8), False, np.ones(3), (0.0, 0.0), 0.0))\n"
        "print(plan(net, goal(haptic=True)).best_action(0))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(100.0, 0.0)"
