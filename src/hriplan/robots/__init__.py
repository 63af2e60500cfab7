"""Robot back ends and the protocol they speak (``hriplan.robots.base``)."""

from hriplan.robots.base import (
    Command,
    Percept,
    RobotBackend,
    SessionInfo,
    VirtualRobot,
    command_from_dict,
    percept_from_dict,
)

__all__ = [
    "Command",
    "Percept",
    "RobotBackend",
    "SessionInfo",
    "VirtualRobot",
    "command_from_dict",
    "percept_from_dict",
]
