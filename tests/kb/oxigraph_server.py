"""A real ``oxigraph serve`` process for tests (the PyPI package ``oxigraph``'s CLI): the
fleet's own :class:`bt_robot.fleet.server.OxigraphServer`."""

from bt_robot.fleet.server import OxigraphServer, free_port, oxigraph_cli

__all__ = ["OxigraphServer", "free_port", "oxigraph_cli"]
