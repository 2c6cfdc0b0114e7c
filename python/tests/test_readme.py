"""The Python examples of the documentation run as written, from the repository root.

- README.md: its ```python blocks, in order, in one fresh interpreter, after only what the
  README's own install line (``pip install ./python``) installs: numpy and sea. pandas
  and Dask are hidden from the interpreter (an import of either fails), so an example
  that needs them fails here.
- docs/python.md: its ```python blocks the same way, with the optional dependencies
  available (the page says which need them).

The examples may write under ``out/`` only, as the README says.
"""

import pathlib
import re
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT

# Blocks the README's install line does not provide are hidden.
HIDE_OPTIONAL = """
import sys
for name in ("pandas", "dask", "distributed"):
    sys.modules[name] = None  # `import name` now raises ImportError
"""


def python_blocks(page: pathlib.Path) -> list:
    """The ```python blocks of a Markdown page, in order."""
    return re.findall(r"^```python\n(.*?)^```", page.read_text(), flags=re.S | re.M)


def run_blocks(page: pathlib.Path, prelude: str = "") -> subprocess.CompletedProcess:
    blocks = python_blocks(page)
    assert blocks, f"{page.name} has no ```python block"
    return subprocess.run(
        [sys.executable, "-c", prelude + "\n".join(blocks)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_the_readme_examples_run_with_what_its_install_line_installs():
    done = run_blocks(ROOT / "README.md", HIDE_OPTIONAL)
    assert done.returncode == 0, done.stderr
    assert (ROOT / "out" / "py" / "run.csv").exists()


def test_the_hidden_packages_are_hidden():
    done = subprocess.run(
        [sys.executable, "-c", HIDE_OPTIONAL + "import pandas"],
        capture_output=True,
        text=True,
    )
    assert done.returncode != 0 and "import of pandas halted" in done.stderr


def test_the_python_api_page_examples_run():
    pytest.importorskip("pandas")
    # Its sweep resumes into out/py-sweep; a sweep left there by other code is refused.
    shutil.rmtree(ROOT / "out" / "py-sweep", ignore_errors=True)
    done = run_blocks(ROOT / "docs" / "python.md")
    assert done.returncode == 0, done.stderr
