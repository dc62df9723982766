"""The README's FMI 3.0 fmpy snippet runs as it is written and prints what its comments say."""

import contextlib
import io
import os
import re

from fmu3_helpers import built_fmu3
from fmu_helpers import ROOT


def readme_section():
    text = (ROOT / "README.md").read_text()
    start = text.index("### FMI 3.0 Co-Simulation")
    return text[start:text.index("\n## ", start)]


def test_the_fmpy_snippet_prints_what_it_says():
    built_fmu3()
    code = re.search(r"```python\n(.*?)```", readme_section(), re.S).group(1)
    # What each print prints is the comment of numbers after it: on its line or on the next.
    numbers = re.compile(r"#((?: [\d.]+)+)$")
    expected = [m.group(1).strip() for line in code.splitlines() if (m := numbers.search(line.strip()))]
    out = io.StringIO()
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        with contextlib.redirect_stdout(out):
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    assert out.getvalue().split("\n")[:-1] == expected
