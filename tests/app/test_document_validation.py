"""Bokeh's checks of every page's document, which the server no longer runs per session
(:func:`rda_app.document.skip_session_validation`)."""

import os
import subprocess
import sys

import pytest
from bokeh.core.validation.check import check_integrity
from bokeh.core.validation.warnings import EMPTY_LAYOUT
from bokeh.document import Document

from rda_app import theme
from rda_app.pages import PAGES

#: the one warning allowed: a result area (an empty Column) is empty until its first result
ALLOWED_WARNINGS = {EMPTY_LAYOUT.code}


@pytest.mark.parametrize("slug", [p.slug for p in PAGES])
def test_every_pages_document_passes_bokehs_checks(slug):
    spec = next(p for p in PAGES if p.slug == slug)
    doc = Document()
    theme.make_template(sidebar=[], main=[spec.create()]).server_doc(doc)
    issues = check_integrity(doc.models)
    assert issues.error == [], [f"E-{i.code} {i.name}: {i.text}" for i in issues.error]
    warnings = [i for i in issues.warning if i.code not in ALLOWED_WARNINGS]
    assert warnings == [], [f"W-{i.code} {i.name}: {i.text}" for i in warnings]


def _validate_doc_setting(env):
    code = ("from bokeh.settings import settings;"
            "import rda_app.document as d; d.skip_session_validation();"
            "print(settings.perform_document_validation())")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_the_server_skips_the_check_unless_the_operator_asks_for_it():
    env = {k: v for k, v in os.environ.items() if k != "BOKEH_VALIDATE_DOC"}
    assert _validate_doc_setting(env) == "False"
    assert _validate_doc_setting({**env, "BOKEH_VALIDATE_DOC": "true"}) == "True"
