"""Sub-commands of ``bt-robot``, one module each.

A command module defines ``NAME`` (the sub-command), ``HELP`` (one line for ``--help``),
``add_arguments(parser)`` and ``run(args) -> int``. The CLI discovers every module in this
package, so adding a command is adding a file. Modules import heavy libraries (torch, sapien,
rdflib) inside ``run`` only, so that ``bt-robot --help`` stays fast.
"""

ORDER = ["run", "fleet", "ask", "sparql", "report", "check", "train", "experiment", "scene", "view"]
