"""The README's "From Python" snippets run as written, in order, in one namespace."""

import contextlib
import io
import re

from conftest import ROOT


def snippets():
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_from_python_snippets_run():
    blocks = snippets()
    assert len(blocks) == 3
    namespace = {}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        for block in blocks:
            exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["stop"].contact_switches > 0
    assert [row["kind"] for row in namespace["table"]][:2] == ["single-sided", "full-contact"]
    assert list(namespace["results"]["row"]) == [0, 1, 2]
    assert "order2" in printed.getvalue()
