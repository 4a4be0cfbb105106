"""The documentation site builds without a warning, covers every id and public name, and links soundly.

Built once per run with Sphinx into a temporary folder (the ``docs`` extra, which ``make test``
installs; skipped without it). The tutorials' code blocks run here too, in the order they appear.
"""

from __future__ import annotations

import html.parser
import importlib
import inspect
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

import mo_lcs_envs
from mo_lcs_envs.registration import ENV_TABLE

pytest.importorskip("sphinx")
pytest.importorskip("myst_parser")
pytest.importorskip("furo")

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
API_MODULES = ("mo_lcs_envs", "mo_lcs_envs.evaluation", "mo_lcs_envs.marl", "mo_lcs_envs.wrappers", "agents")


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    result = subprocess.run(
        [sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert result.returncode == 0, f"the site has warnings:\n{result.stderr}"
    return out


class _Page(html.parser.HTMLParser):
    """The ids, links and images of one HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.links: list[str] = []
        self.images: list[tuple[str, str | None]] = []  # (src, the last id seen before it)
        self._last_id: str | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        if values.get("id"):
            self.ids.add(values["id"])
            self._last_id = values["id"]
        if tag == "a" and values.get("href"):
            self.links.append(values["href"])
        if tag == "img" and values.get("src"):
            self.images.append((values["src"], self._last_id))


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _anchor(env_id: str) -> str:
    return re.sub(r"[^a-z0-9-]", "", env_id.lower())


def test_every_registered_id_has_a_page_with_a_picture_that_exists(site):
    for row in ENV_TABLE:
        page_path = site / "envs" / f"{row.family}.html"
        page = _parse(page_path)
        anchor = _anchor(row.id)
        assert anchor in page.ids, f"{row.id} has no section on {page_path.name}"
        images = [src for src, section in page.images if section == anchor or row.id in src]
        assert images, f"{row.id}'s section shows no image"
        for src in images:
            assert (page_path.parent / unquote(src)).is_file(), f"{row.id}: {src} is missing"


def _public(module_name: str) -> list[str]:
    module = importlib.import_module(module_name)
    names = getattr(module, "__all__", None) or [n for n in dir(module) if not n.startswith("_")]
    out = []
    for name in names:
        value = getattr(module, name)
        if inspect.ismodule(value):  # a submodule: its own public callables
            out += [f"{value.__name__}.{n}" for n in _public(value.__name__) if "." not in n]
        elif inspect.isclass(value) or inspect.isfunction(value):
            out.append(f"{module_name}.{name}")
    return out


def test_every_public_class_and_function_is_in_the_api_reference(site):
    ids = set()
    for page in (site / "api").glob("*.html"):
        ids |= _parse(page).ids
    missing = []
    for module_name in API_MODULES:
        for name in _public(module_name):
            short = name.rsplit(".", 1)[-1]
            # a class documented where it is defined appears under that module's name
            if name not in ids and not any(i.endswith(f".{short}") for i in ids):
                missing.append(name)
    assert not missing, f"not in the API reference: {missing}"


def test_no_internal_link_is_broken(site):
    pages = {path: _parse(path) for path in site.rglob("*.html")}
    broken = []
    for path, page in pages.items():
        for link in page.links + [src for src, _ in page.images]:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith(("mailto:", "javascript:")):
                continue
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{path.relative_to(site)}: {link}")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{path.relative_to(site)}: {link} (no such anchor)")
    assert not broken, "broken links:\n" + "\n".join(sorted(set(broken))[:50])


def test_the_landing_page_has_the_install_and_the_two_commands(site):
    text = re.sub(r"<[^>]+>", "", (site / "index.html").read_text(encoding="utf-8"))
    text = " ".join(text.split())
    assert "pip install mo-lcs-envs" in text and "make demo" in text and "make test" in text
    assert "[coin, time]" in text and "[time, treasure]" in text


def _blocks(page: Path, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", page.read_text(encoding="utf-8"), flags=re.S | re.M)


@pytest.mark.parametrize("name", ["benchmark_your_agent", "render_rollouts"])
def test_the_tutorials_code_runs(name, tmp_path, monkeypatch):
    page = DOCS / "tutorials" / f"{name}.md"
    blocks = _blocks(page, "python")
    assert blocks, f"{page} has no python block"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": f"tutorial_{name}"}
    for block in blocks:
        exec(compile(block, str(page), "exec"), namespace)
    for command in _blocks(page, "sh"):
        if name == "render_rollouts":  # the saved agent the command renders
            import gymnasium as gym

            from agents import MOXCS

            env = gym.make("MOMaze4-v0")
            agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, seed=0)
            agent.learn(env, 5)
            (tmp_path / "runs" / "demo").mkdir(parents=True)
            agent.save(tmp_path / "runs" / "demo" / "moxcs-seed0.npz")
        args = shlex.split(command)
        assert args[0] == "mo-lcs"
        script = Path(sys.executable).with_name("mo-lcs")
        result = subprocess.run([str(script), *args[1:]], capture_output=True, text=True, timeout=600)
        assert result.returncode == 0, result.stdout + result.stderr
    assert mo_lcs_envs.__version__


AGENT_PAGES = ["xcs", "moxcs", "pareto_xcs", "pql", "q_learning"]


@pytest.mark.parametrize("name", AGENT_PAGES)
def test_the_agent_pages_code_runs(name, tmp_path, monkeypatch):
    """Every python block of an agent page, in order, in one namespace: the quick start at the top and
    the worked example that reads what it learned (its asserts check what the page says it shows)."""
    page = DOCS / "agents" / f"{name}.md"
    blocks = _blocks(page, "python")
    assert len(blocks) >= 2, f"{page} needs its quick start and its worked example"
    monkeypatch.chdir(tmp_path)  # the quick starts save the agent to the working folder
    namespace: dict = {"__name__": f"agent_page_{name}"}
    for block in blocks:
        exec(compile(block, str(page), "exec"), namespace)


@pytest.mark.parametrize("name", AGENT_PAGES)
def test_every_agent_page_has_the_same_sections(name):
    headings = re.findall(r"^## (.+)$", (DOCS / "agents" / f"{name}.md").read_text(encoding="utf-8"), re.M)
    for section in ("The algorithm", "Defaults and presets", "Deviations", "Reproducing the numbers"):
        assert any(h.startswith(section) for h in headings), f"{name}.md has no '{section}' section"
    assert "Results" in headings and any(h.startswith("Worked example") for h in headings), headings
    assert f"```{{include}} results/{name}.md" in (DOCS / "agents" / f"{name}.md").read_text(encoding="utf-8")
