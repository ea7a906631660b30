"""A fleet: N robots in N homes sharing general knowledge on one SPARQL 1.1 server.

* :mod:`bt_robot.fleet.shared` writes what people in a home confirmed into the server's shared
  graph, with provenance naming the home and the person, and reads the pooled facts back;
* :mod:`bt_robot.fleet.server` starts and watches ``oxigraph serve`` (``--serve``);
* :mod:`bt_robot.fleet.runner` runs the homes, one session at a time, as local processes or
  Ray tasks, and writes the fleet's summary.

Each home keeps its own knowledge base (experience and all) in its run directory; only the
general facts people confirmed leave it. See docs/fleet.md.
"""
