"""The documentation site: it builds with `mkdocs build --strict` (no broken link, no missing
reference, no page left out of the navigation), its API reference documents every public name,
the README is a landing page into it (the pages' Python blocks run in tests/test_readme.py), and
every figure it shows was drawn by today's figure code."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import floewarp
from floewarp import figures

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(ROOT / "studies"))
import make_figures  # noqa: E402  (studies/make_figures.py: which command draws which shipped figure)


def test_the_site_builds_strictly(tmp_path):
    """`mkdocs build --strict` succeeds: every link between pages and to their figures resolves,
    every API reference is found, every page is in the navigation."""
    completed = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                               cwd=ROOT, capture_output=True, text=True, timeout=240,
                               env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert completed.returncode == 0, completed.stderr[-4000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    for module, names in floewarp.PUBLIC.items():
        for name in names:
            assert f'id="floewarp.{module}.{name}"' in api, f"{module}.{name} is not in the API reference"


def test_the_api_page_names_every_public_name():
    """docs/api.md has an entry for every name floewarp exports (floewarp.PUBLIC), from the module
    that defines it, and for the public toolkit module: a new public name cannot be left out."""
    page = (DOCS / "api.md").read_text()
    missing = [f"{module}.{name}" for module, names in floewarp.PUBLIC.items() for name in names
               if f"::: floewarp.{module}.{name}\n" not in page]
    assert not missing, missing
    assert "::: floewarp.experiments\n" in page


def test_the_readme_is_a_landing_page():
    """README.md fits on a screen or two (at most about 150 lines) and links into the site's pages,
    each of which exists."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    links = re.findall(r"\]\((docs/[^)#]+)", text)
    assert len(links) >= 10
    for link in links:
        assert (ROOT / link).exists(), link


#: Every figure the README and the site show, by name.
SHOWN = sorted({name for page in [ROOT / "README.md", *DOCS.glob("*.md")]
                for name in re.findall(r"figures/([\w.-]+\.png)", page.read_text())})


def test_every_shown_figure_has_a_command_that_draws_it():
    """Each figure the docs show exists in docs/figures and is drawn by a command of
    studies/make_figures.py, or is listed there as pending with its reason."""
    drawn = {name for _, names in make_figures.COMMANDS.values() for name in names}
    assert len(SHOWN) >= 10
    for name in SHOWN:
        assert (DOCS / "figures" / name).exists(), name
        assert name in drawn or name in make_figures.PENDING, f"{name}: no command of studies/make_figures.py draws it"


@pytest.mark.parametrize("name", [n for n in SHOWN if n not in make_figures.PENDING])
def test_a_shown_figure_was_drawn_by_todays_figure_code(name):
    """The figure's PNG records floewarp's version, the command that drew it, and the hash of each
    source file that drew it (floewarp/figures.py, and the study script for a study's figure):
    each equals today's file's. A figure drawn before a change to its code fails here until
    `python studies/make_figures.py --only NAME` redraws it."""
    provenance = figures.figure_provenance(DOCS / "figures" / name)
    assert provenance.get("Software", "").startswith("floewarp "), (name, provenance)
    assert provenance.get("Source", "").startswith(("floewarp ", "python studies/")), (name, provenance)
    code = provenance[figures.CODE_KEY]
    assert "floewarp/figures.py" in code
    for source, recorded in code.items():
        assert recorded == figures.code_hash(ROOT / source), f"{name} was drawn by an older {source}: redraw it"


def test_figures_record_where_they_came_from(tmp_path):
    """studies/make_figures.py --quick redraws a study's figure and a command's (here the forcing
    comparison and the sweep's regime map) each in its own process: the PNGs name the command
    that drew them, as typed, and today's code."""
    make_figures.main(["--quick", "--only", "surge_rao_forcing.png", "regime_probability.png", "--out", str(tmp_path)])
    study = figures.figure_provenance(tmp_path / "forcing" / "surge_rao_forcing.png")
    assert study["Source"].startswith("python studies/forcing_validation.py --out ") and "--quick" in study["Source"]
    assert study[figures.CODE_KEY]["studies/forcing_validation.py"] == figures.code_hash(ROOT / "studies/forcing_validation.py")
    sweep = figures.figure_provenance(tmp_path / "sweep" / "regime_probability.png")
    assert sweep["Source"].startswith("floewarp sweep --out ") and set(sweep[figures.CODE_KEY]) == {"floewarp/figures.py"}
