"""Experiments that measure the robot's learning components (session protocol of the KGE, ...)."""
