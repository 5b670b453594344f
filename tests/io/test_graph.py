import subprocess
import sys

import expnet
from tests.io.test_network_file import grown


def test_networkx_and_graphml(tmp_path):
    import networkx as nx

    net = grown()
    g = expnet.to_networkx(net)
    assert g.number_of_nodes() == net.n_experiences and g.number_of_edges() == net.n_links
    link = net.links[0]
    assert g.edges[link.source, link.target, 0]["v"] == link.motor[0]
    expnet.write_graphml(net, tmp_path / "n.graphml")
    back = nx.read_graphml(tmp_path / "n.graphml")
    assert back.number_of_edges() == net.n_links
    undetected = [n for n, d in g.nodes(data=True) if not d["detected"]]
    assert all("x" not in g.nodes[n] for n in undetected)


def test_export_without_networkx_names_the_extra_to_install(tmp_path):
    code = (
        "import sys; sys.modules['networkx'] = None\n"  # networkx made unimportable
        "import expnet\n"
        "net = expnet.ExperienceNetwork.pioneer()\n"
        "try:\n"
        f"    expnet.write_graphml(net, {str(tmp_path / 'n.graphml')!r})\n"
        "except expnet.ExpnetError as err:\n"
        "    print(err)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "exporting a network needs networkx: pip install 'expnet[graph]'"
    assert not (tmp_path / "n.graphml").exists()
