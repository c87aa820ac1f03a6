"""Every Python block of README.md runs as written, on its own, in a fresh namespace.

Each ```python block is executed verbatim (no text replaced, nothing predefined) in an empty
namespace, in a temporary working directory (a block may write files such as ``run.csv``).
A block that needs a name it does not define fails here: the README must be copy-pasteable.
"""

import os
import re
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


def _blocks():
    """``(heading, line, code)`` of every python block, with the section it is in."""
    out = []
    for m in re.finditer(r"```python\n(.*?)```", README, flags=re.S):
        before = README[:m.start()]
        heading = (re.findall(r"^#+ (.+)$", before, flags=re.M) or ["(top)"])[-1]
        out.append((heading, before.count("\n") + 2, m.group(1)))
    return out


#: sections whose blocks are still being written by their owners (reported; the test runs and shows them)
#: README sections whose blocks cannot run yet, with the reason (none now)
PENDING = {}


def _cases():
    for heading, line, code in _blocks():
        marks = [pytest.mark.xfail(reason=PENDING[heading], strict=False)] if heading in PENDING else []
        yield pytest.param(code, marks=marks,
                           id=f"line{line}-{re.sub(r'[^A-Za-z0-9]+', '-', heading).strip('-')[:40]}")


@pytest.mark.parametrize("code", list(_cases()))
def test_readme_block_runs_as_written(code, tmp_path):
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})  # noqa: S102 - our own README
    finally:
        os.chdir(cwd)


def test_readme_has_python_blocks():
    assert len(_blocks()) >= 4
