"""bt-robot: a robot that learns a household's knowledge from the people in it."""

__version__ = "0.1.0"
