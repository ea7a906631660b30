"""rdflib's SPARQL store with its query answers read through a byte cap.

rdflib's connector reads an endpoint's whole answer into memory before parsing it, so an
endpoint that answers with a body that does not end (or one of gigabytes) grows the process
until it is killed. :class:`CappedEndpointStore` sends the same GET request (the query, the
default graph, rdflib's ``Accept`` list) but reads at most :data:`bt_robot.kb.remote.RESPONSE_BYTES`
(one byte past is enough to refuse it), then hands the bytes to rdflib's result parsers.
"""

from __future__ import annotations

from io import BytesIO
from urllib.parse import urlencode
from urllib.request import Request, urlopen

from rdflib.plugins.stores.sparqlstore import SPARQLUpdateStore
from rdflib.query import Result
from rdflib.term import BNode

from bt_robot.kb.remote import RESPONSE_BYTES, read_response


class CappedEndpointStore(SPARQLUpdateStore):
    """A :class:`SPARQLUpdateStore` whose query answers longer than ``max_bytes`` are a one-line
    :class:`bt_robot.errors.UserError` naming the endpoint, read no further."""

    max_bytes = RESPONSE_BYTES

    def _query(self, query: str, default_graph: str | None = None, named_graph: str | None = None) -> Result:
        """One query as rdflib's connector sends it (GET), its answer read through the cap."""
        self._queries += 1
        params = {"query": query}
        if default_graph is not None and not isinstance(default_graph, BNode):
            params["default-graph-uri"] = default_graph
        url = f"{self.query_endpoint}?{urlencode(params)}"
        # no timeout argument: the socket's default, which RemoteBackend.query sets around each query
        try:
            with urlopen(Request(url, headers={"Accept": self.response_mime_types()})) as res:
                raw = read_response(res, str(self.query_endpoint), self.max_bytes)
                ctype = (res.headers.get("Content-Type") or "").split(";")[0]
        except OSError as exc:  # as rdflib's connector does for a GET: RemoteBackend.query words it
            raise ValueError(f"the query request failed: {exc}") from None
        return Result.parse(BytesIO(raw), content_type=ctype)
