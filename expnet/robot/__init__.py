"""The robot seam: the ``Robot`` protocol and its ``Frame`` (numpy only), perception (OpenCV), the
agent that grounds the EN from a robot's frames, controllers, and fault injection.

Importing ``expnet.robot`` or ``expnet.robot.protocol`` needs no OpenCV: a bridge to a real robot
implements the protocol without the rest.
"""

from expnet.robot.protocol import Frame, FrameError, Plain, Robot, check_frame, check_image

__all__ = ["Frame", "FrameError", "Plain", "Robot", "check_frame", "check_image"]
