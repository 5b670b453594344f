"""Every figure in README and docs/ is made by tools/figures.py from committed data, and is current:
its data and its image still have the hashes recorded when it was made."""

import importlib.util
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("figures", ROOT / "tools" / "figures.py")
figures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(figures)


def test_every_figure_is_made_from_its_committed_data_and_shown():
    found = figures.problems()
    assert not found, "\n".join(found)


def _tree(tmp_path, monkeypatch):
    """A copy of the docs' figures, their data and the manifest under ``tmp_path``, as the module sees it."""
    manifest = json.loads(figures.MANIFEST.read_text(encoding="utf-8"))
    for rel, entry in manifest.items():
        for path in (rel, *entry["inputs"]):
            (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / path, tmp_path / path)
    (tmp_path / "docs" / "img" / "figures.json").write_text(json.dumps(manifest), encoding="utf-8")
    links = "".join(f"![f]({Path(rel).relative_to('docs')})\n" for rel in manifest)
    (tmp_path / "docs" / "index.md").write_text(links, encoding="utf-8")
    (tmp_path / "README.md").write_text("", encoding="utf-8")
    monkeypatch.setattr(figures, "ROOT", tmp_path)
    monkeypatch.setattr(figures, "DOCS", tmp_path / "docs")
    monkeypatch.setattr(figures, "MANIFEST", tmp_path / "docs" / "img" / "figures.json")
    made = {
        name: (tmp_path / path.relative_to(ROOT), maker) for name, (path, maker) in figures.FIGURES.items()
    }
    monkeypatch.setattr(figures, "FIGURES", made)
    return manifest


def test_a_figure_whose_data_changed_is_stale(tmp_path, monkeypatch):
    manifest = _tree(tmp_path, monkeypatch)
    assert figures.problems() == []
    source = next(iter(manifest["docs/img/fig5_networks.png"]["inputs"]))
    with (tmp_path / source).open("a", encoding="utf-8") as f:
        f.write(" ")
    assert figures.problems() == [
        f"docs/img/fig5_networks.png: {source} changed since it was made (python tools/figures.py home)"
    ]


def test_an_image_edited_by_hand_an_unknown_image_and_a_missing_one_are_named(tmp_path, monkeypatch):
    _tree(tmp_path, monkeypatch)
    with (tmp_path / "docs" / "img" / "peers.png").open("ab") as f:
        f.write(b"\0")
    (tmp_path / "docs" / "img" / "sketch.png").write_bytes(b"")
    with (tmp_path / "docs" / "index.md").open("a", encoding="utf-8") as f:
        f.write("![gone](img/gone.png)\n")
    assert sorted(figures.problems()) == [
        "docs/img/peers.png: not the image tools/figures.py made (edited by hand?)",
        "docs/img/sketch.png: no function of tools/figures.py makes it",
        "docs/index.md: shows img/gone.png, which does not exist",
    ]
