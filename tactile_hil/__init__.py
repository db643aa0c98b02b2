"""tactile-hil: the flight path and the flight envelope, shown on the pilot's torso."""

__version__ = "0.1.0"
