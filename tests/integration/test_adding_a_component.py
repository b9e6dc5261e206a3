"""docs/adding-a-component.md: its code blocks run, in order, and its tests pass.

The page's component (a tuned torsional vibration absorber) is checked there against
two closed forms: the natural frequency of two inertias on a spring, and a relaxed
spring at steady speed; and its type against the registry's parameter checks.
"""

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "adding-a-component.md"
TEXT = DOC.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, flags=re.S)
TESTS = re.findall(r"^def (test_\w+)\(", TEXT, flags=re.M)


@pytest.fixture(scope="module")
def page():
    scope: dict = {"__name__": "adding_a_component"}
    for i, block in enumerate(BLOCKS, start=1):
        exec(compile(block, f"{DOC.name}, block {i}", "exec"), scope)  # noqa: S102 - the page's code
    return scope


def test_the_page_has_its_steps():
    assert len(BLOCKS) == 5
    assert len(TESTS) == 3


@pytest.mark.parametrize("name", TESTS)
def test_page_test(page, name):
    page[name]()
