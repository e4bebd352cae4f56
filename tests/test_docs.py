"""The documentation: the README is a landing page whose headline is the benchmark's, every
python snippet of the README and the docs runs, and every registered id and every controller
name has its generated page (the site itself is built by the test command, warnings as errors)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import baselines
from crane_gym.registration import ENV_IDS
from crane_lab.headline import headline

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
import generated_pages  # noqa: E402

#: Gymnasium's sections of an environment's documentation.
SECTIONS = (
    "Description",
    "Action Space",
    "Observation Space",
    "Rewards",
    "Starting State",
    "Episode End",
    "Arguments",
    "Version History",
)


def python_blocks(path: Path) -> list[str]:
    """The fenced ``python`` blocks of a markdown file, in order."""
    return re.findall(r"^```python\n(.*?)^```", path.read_text(), flags=re.S | re.M)


PAGES_WITH_CODE = [p for p in [ROOT / "README.md", *sorted(DOCS.glob("*.md"))] if python_blocks(p)]


def test_the_readme_is_a_landing_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    for needed in ("pip install crane-gym", "pip install 'crane-gym[agents]'", "bash scripts/main.sh"):
        assert needed in text
    for link in re.findall(r"`(docs/[^`]+\.md)`", text):
        assert (ROOT / link).exists(), link


def test_the_readme_headline_is_the_benchmarks():
    results = json.loads((DOCS / "benchmark" / "results.json").read_text())
    assert headline(results) in (ROOT / "README.md").read_text()


@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=lambda p: p.name)
def test_every_snippet_runs(page, tmp_path):
    """The page's python blocks, one after another in one fresh interpreter, from an empty
    folder (so that nothing but the installed packages is at hand)."""
    code = "\n\n".join(python_blocks(page))
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]


def test_every_id_and_every_controller_has_its_page(tmp_path):
    generated_pages.generate(root=tmp_path)
    for env_id in ENV_IDS:
        page = (tmp_path / "environments" / f"{generated_pages.page_name(env_id)}.md").read_text()
        assert page.startswith(f"# {env_id}\n")
        for section in SECTIONS:
            assert f"## {section}" in page, (env_id, section)
    index = (tmp_path / "controllers" / "index.md").read_text()
    for name in baselines.REGISTRY:
        page = (tmp_path / "controllers" / f"{name}.md").read_text()
        assert ".. autoclass::" in page and ".. automodule::" in page
        assert f"``{name}``" in index, name


#: What the build's numpydoc validation checks on every entry of the API page (docs/conf.py).
API_CHECKS = {"GL08", "PR01", "PR02", "RT01"}


def test_the_api_page_documents_every_export_with_its_parameters():
    from numpydoc.validate import validate

    import agents
    import crane_gym

    page = (DOCS / "api.md").read_text()
    entries = re.findall(r"^\.\. auto(function|class|exception|data):: (\S+)", page, flags=re.M)
    documented = {name.rsplit(".", 1)[-1] for _, name in entries} | set(re.findall(r"`(\w+Env)`", page))
    for package in (crane_gym, baselines, agents):
        missing = set(package.__all__) - documented - {"__version__"}
        assert not missing, f"{package.__name__} exports {sorted(missing)} that docs/api.md does not document"
    members = re.findall(r"^\.\. autoclass:: (\S+)\n   :members: (.+)$", page, flags=re.M)
    names = [name for kind, name in entries if kind != "data"]
    names += [f"{cls}.{m.strip()}" for cls, listed in members for m in listed.split(",")]
    for name in names:
        errors = [f"{code}: {text}" for code, text in validate(name)["errors"] if code in API_CHECKS]
        assert not errors, (name, errors)


def test_paper_mentions_link_to_the_references():
    text = "paper 000's rig, `paper 001` in code, and Paper 003.\n```python\n# paper 002\n```"
    linked = generated_pages.link_papers(text)
    assert "{ref}`paper 000 <paper000>`" in linked and "{ref}`Paper 003 <paper003>`" in linked
    assert "`paper 001`" in linked and "# paper 002" in linked
    references = (DOCS / "references.md").read_text()
    for n in range(4):
        assert f"(paper00{n})=" in references


def test_the_animation_shows_the_best_controller_beside_the_best_agent(tmp_path, monkeypatch):
    from PIL import Image

    from crane_lab import animation

    monkeypatch.setattr(animation, "MAX_SECONDS", 1.0)
    results = json.loads((DOCS / "benchmark" / "results.json").read_text())
    path = animation.animate("CraneGym/Crane1D-v0", results["CraneGym/Crane1D-v0"], tmp_path)
    gif = Image.open(path)
    assert gif.size == (2 * animation.WIDTH, animation.HEIGHT)
    assert gif.n_frames == round(1.0 * animation.FPS) + 1
    assert path.stat().st_size < 250 * 1024
