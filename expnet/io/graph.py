"""Export to networkx and GraphML, for other graph tools (Gephi, Cytoscape, yEd).

networkx is optional (``pip install 'expnet[graph]'``); it is imported only when asked for.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from expnet.core.errors import ExpnetError
from expnet.core.network import ExperienceNetwork
from expnet.io.files import write_atomic
from expnet.io.network_file import SCHEMA

if TYPE_CHECKING:
    import networkx


def _networkx() -> Any:
    try:
        import networkx as nx
    except ImportError:
        raise ExpnetError("exporting a network needs networkx: pip install 'expnet[graph]'") from None
    return nx


def to_networkx(net: ExperienceNetwork) -> networkx.MultiDiGraph:
    """The network as a ``networkx.MultiDiGraph`` (requires ``pip install 'expnet[graph]'``).

    Nodes carry ``count`` and the features (gated-off values omitted); edges carry ``key`` = link id,
    the motor elements by name, ``time`` and ``count``.
    """
    nx = _networkx()
    g = nx.MultiDiGraph(schema=SCHEMA)
    for e in net.experiences:
        attrs = {k: v for k, v in e.features.items() if not (isinstance(v, float) and math.isnan(v))}
        g.add_node(e.id, count=e.count, **attrs)
    for link in net.links:
        motor = dict(zip(net.motor.names, link.motor, strict=True))
        g.add_edge(link.source, link.target, key=link.id, time=link.time, count=link.count, **motor)
    return g


def write_graphml(net: ExperienceNetwork, path: str | Path) -> None:
    """Export the network to GraphML for other graph tools (Gephi, Cytoscape, yEd), atomically."""
    nx = _networkx()
    buf = io.BytesIO()
    nx.write_graphml(to_networkx(net), buf)
    write_atomic(path, buf.getvalue().decode("utf-8"))
