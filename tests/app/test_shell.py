"""App shell: page registry, navigation, one set of objects per session."""

import ast
import pathlib

import panel as pn

from rda_app import pages, theme
from rda_app.shell import AppShell, build_app

APP_DIR = pathlib.Path(__file__).resolve().parents[2] / "rda_app"


def test_registry_pages_are_viewers_and_every_navigation_button_opens_its_page():
    slugs = [p.slug for p in pages.PAGES]
    assert slugs[0] == "simulate" and "about" in slugs
    assert len(set(slugs)) == len(slugs)
    assert pages.find("nonsense") is pages.PAGES[0]
    shell = AppShell()
    assert list(shell.nav.options.values()) == slugs
    for spec in pages.PAGES:                 # each button of the navigation, as a click sets it
        shell.nav.value = spec.slug
        assert shell.page == spec.slug and shell.current is shell.page_object(spec.slug)
        assert isinstance(shell.current, pn.viewable.Viewer)
        assert type(shell.current).__name__ == spec.target.split(":")[1]


def test_navigation_switches_pages():
    shell = AppShell()
    assert shell.page == "simulate"
    assert type(shell.current).__name__ == "SimulatePage"
    shell.nav.value = "about"
    assert shell.page == "about"
    assert type(shell.current).__name__ == "AboutPage"
    simulate = shell.page_object("simulate")
    shell.page = "simulate"
    assert shell.current is simulate  # a page keeps its state within the session
    shell.page = "no-such-page"
    assert shell.page == "simulate" and shell.nav.value == "simulate"


def test_each_session_gets_its_own_objects():
    a, b = AppShell(), AppShell()
    pa, pb = a.page_object("simulate"), b.page_object("simulate")
    assert pa is not pb and pa.picker is not pb.picker and pa.plots.source is not pb.plots.source
    pa.solver.duration.value = 5.0
    assert pb.solver.duration.value == 60.0


def test_template_uses_local_assets():
    tmpl = build_app()
    assert isinstance(tmpl, pn.template.BootstrapTemplate)
    assert tmpl.logo == theme.LOGO and tmpl.favicon == theme.FAVICON
    assert theme.CSS in tmpl.config.css_files
    for url in (theme.LOGO, theme.FAVICON, theme.CSS):
        assert not url.startswith(("http:", "https:", "//", "/"))


def test_about_page_cites_the_paper():
    about = pages.find("about").create()
    text = " ".join(getattr(o, "object", "") for o in about.__panel__().objects)
    assert "Software for modelling and simulation of a remotely-operated vehicle (ROV)" in text
    assert "Chin" in text and "Lau" in text and "Low" in text and "Seet" in text
    assert "@article" in text and "How to cite" in text


def _imports(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            names.add(node.module or "")
            if any(a.name == "*" for a in node.names):
                raise AssertionError(f"star import in {path}")
    return names


#: the shell and the Simulate page (other pages have their own tests)
SHELL_MODULES = ("__init__.py", "app.py", "shell.py", "theme.py", "jobs.py", "runner.py", "results.py",
                 "signals.py", "pages/__init__.py", "pages/simulate.py", "pages/about.py",
                 "components/__init__.py", "components/commands.py", "components/errors.py",
                 "components/controller_editor.py", "components/plots.py", "components/solver.py",
                 "components/vehicle_picker.py")


def test_app_has_no_numerics():
    """The shell and Simulate page call rda_core's public API; numpy only to show degrees."""
    for path in (APP_DIR / m for m in SHELL_MODULES):
        mods = _imports(path)
        assert not any(m.startswith(("scipy", "control", "slycot")) for m in mods), path
        assert not any(m.startswith("rda_core.") for m in mods), f"{path}: use the public rda_core API"
        if "numpy" in mods:
            assert path.name == "results.py", path


def test_only_the_requested_page_is_built(monkeypatch):
    """``?page=about`` builds that page alone (building Simulate first would cost its plots and scenario)."""
    from rda_app import shell as shell_module
    built = []
    create = pages.PageSpec.create
    monkeypatch.setattr(pages.PageSpec, "create", lambda spec: built.append(spec.slug) or create(spec))
    monkeypatch.setattr(shell_module, "requested_page", lambda: "about")
    build_app()
    assert built == ["about"]
    monkeypatch.setattr(shell_module, "requested_page", lambda: "no-such-page")
    build_app()
    assert built == ["about", "simulate"]
