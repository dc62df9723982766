"""`brake-corner sensitivity` against SALib's sobol.analyze on the same rows: Ishigami's function
evaluated on `brake-corner sweep --design-only`'s rows, with and without second order, and with
failed rows whose base points both leave out. The point estimates agree within 1e-9; the
bootstrap half-widths (other resamples, the same definition) agree within their own scatter."""

import json
import math

import numpy as np
import pytest
from SALib.analyze import sobol

from fmu_helpers import built_cli

PARAMETERS = ["phi[1]", "phi[2]", "phi[3]"]


def ishigami(x):
    return np.sin(x[:, 0]) + 7.0 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])


def design_text(base, second_order):
    bounds = f"{{ min = {-math.pi!r}, max = {math.pi!r} }}"
    lines = [
        'design = "sobol"',
        f"base = {base}",
        "seed = 99",
        f"second_order = {'true' if second_order else 'false'}",
        "[parameters]",
        "Omega0 = 50.0",
    ] + [f'"{p}" = {bounds}' for p in PARAMETERS]
    return "\n".join(lines) + "\n"


def rows_and_y(cli, tmp_path, base, second_order):
    """The design, its design-only rows (header, numbers) and Ishigami's y of each."""
    design = tmp_path / "ishigami.toml"
    design.write_text(design_text(base, second_order))
    rows = tmp_path / "rows.csv"
    cli("sweep", design, "--design-only", rows)
    lines = rows.read_text().splitlines()
    header = lines[0].split(",")
    table = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert header == ["row", "Omega0"] + PARAMETERS
    assert list(table[:, 0]) == list(range(len(table)))
    return design, lines, table, ishigami(table[:, 2:])


def analyze(cli, tmp_path, design, lines, y, errors=()):
    results = tmp_path / "results.csv"
    text = [lines[0] + ",error,y"]
    for i, line in enumerate(lines[1:]):
        text.append(f"{line},{'failed' if i in errors else ''},{float(y[i])!r}")
    results.write_text("\n".join(text) + "\n")
    return json.loads(cli("sensitivity", results, "--design", design, "--outputs", "y", "--json"))


@pytest.fixture(scope="module")
def cli():
    binary = built_cli()

    def run(*args):
        import subprocess

        done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


@pytest.mark.parametrize("second_order", [False, True])
def test_point_estimates_equal_salibs_and_the_intervals_its_scatter(cli, tmp_path, second_order):
    base, d = 2048, len(PARAMETERS)
    design, lines, table, y = rows_and_y(cli, tmp_path, base, second_order)
    assert len(y) == base * (2 * d + 2 if second_order else d + 2)
    ours = analyze(cli, tmp_path, design, lines, y)["outputs"][0]
    problem = {"num_vars": d, "names": PARAMETERS, "bounds": [[-math.pi, math.pi]] * d}
    salib = sobol.analyze(problem, y, calc_second_order=second_order, num_resamples=1000, seed=5)
    for j, name in enumerate(PARAMETERS):
        index = next(i for i in ours["indices"] if i["parameter"] == name)
        for key in ("S1", "ST"):
            assert abs(index[key] - salib[key][j]) < 1e-9, (name, key, index[key], salib[key][j])
            # Two bootstraps of 1000 resamples: each half-width within ≈ 3 % of the true one.
            ratio = index[f"{key}_conf"] / salib[f"{key}_conf"][j]
            assert 0.85 < ratio < 1.18, (name, key, index[f"{key}_conf"], salib[f"{key}_conf"][j])
    if second_order:
        assert len(ours["S2"]) == 3
        for pair in ours["S2"]:
            j, k = (PARAMETERS.index(p) for p in pair["parameters"])
            assert abs(pair["S2"] - salib["S2"][j, k]) < 1e-9, (pair, salib["S2"][j, k])
            assert 0.85 < pair["S2_conf"] / salib["S2_conf"][j, k] < 1.18, (pair, salib["S2_conf"][j, k])
    else:
        assert ours["S2"] == []


def test_a_failed_row_leaves_out_its_base_point_as_salib_would_without_it(cli, tmp_path):
    base, d = 256, len(PARAMETERS)
    design, lines, table, y = rows_and_y(cli, tmp_path, base, False)
    per_block = d + 2
    # Rows 3 (base point 0), 41 and 42 (base point 8), 1023 (the last row: base point 255).
    errors = {3, 41, 42, base * per_block - 1}
    ours = analyze(cli, tmp_path, design, lines, y, errors)["outputs"][0]
    assert (ours["base_points_used"], ours["base_points_left_out"]) == (base - 3, 3)
    kept = np.concatenate([y[j * per_block : (j + 1) * per_block] for j in range(base) if j not in (0, 8, base - 1)])
    problem = {"num_vars": d, "names": PARAMETERS, "bounds": [[-math.pi, math.pi]] * d}
    salib = sobol.analyze(problem, kept, calc_second_order=False, num_resamples=10, seed=1)
    for j, name in enumerate(PARAMETERS):
        index = next(i for i in ours["indices"] if i["parameter"] == name)
        assert abs(index["S1"] - salib["S1"][j]) < 1e-9 and abs(index["ST"] - salib["ST"][j]) < 1e-9
