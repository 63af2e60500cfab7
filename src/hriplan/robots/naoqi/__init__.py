"""NAOqi back end for NAO and Pepper (``pip install 'hriplan[naoqi]'``): see ``docs/robots.md``."""

from hriplan.robots.naoqi.backend import EVENT_KEYS, GESTURES, LANGUAGES, NaoqiRobot

__all__ = ["EVENT_KEYS", "GESTURES", "LANGUAGES", "NaoqiRobot"]
