"""The behaviour hashes of docs/architecture.md ("Behaviour hashes"), stored and checked bit
for bit: the CSV of `brake-corner simulate` with nothing set, and fmpy's 13 outputs of the
FMI 2.0 FMU over the paper's stop. A change of behaviour changes these and is announced."""

import hashlib
import subprocess

from fmpy import simulate_fmu

from fmu_helpers import built_cli, built_fmu

SIMULATE_CSV_SHA256 = "8f9915c8752965bfc2ccf23c530319e84beda96aef4cc96ebcedd0bee47e7ad9"
FMPY_OUTPUTS_SHA256 = "b34e62c766ddc93191def256946601614187d54cef8c3da445cdd5f4232ec0ed"
FMPY_OUTPUTS = ["T", "T_norm", "theta1", "omega1", "theta2", "omega2", "delta", "Tf", "p", "dtv", "contact", "events", "stuck"]


def test_simulate_csv_is_the_stored_one(tmp_path):
    csv = tmp_path / "stop.csv"
    subprocess.run([str(built_cli()), "simulate", "--csv", str(csv)], check=True, stdout=subprocess.DEVNULL)
    assert hashlib.sha256(csv.read_bytes()).hexdigest() == SIMULATE_CSV_SHA256


def test_fmpy_outputs_are_the_stored_ones():
    result = simulate_fmu(str(built_fmu()), stop_time=21.0, output_interval=2**-11, output=FMPY_OUTPUTS)
    assert len(result) == 43009
    assert hashlib.sha256(result.tobytes()).hexdigest() == FMPY_OUTPUTS_SHA256
