"""The EN on a ROS 2 robot over Zenoh: messages, robot config, ``Ros2Robot``, ``sim-robot``."""
