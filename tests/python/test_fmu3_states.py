"""FMI 3.0 FMU states: serialized in Step Mode or at an event in Event Mode, they continue in a
fresh process bit for bit; truncated, damaged or foreign bytes (another FMI version's state)
are refused with fmi3Error and a logged reason."""

import subprocess
from ctypes import POINTER, byref, c_ubyte, c_void_p, cast, create_string_buffer

import numpy as np

import fmu3_helpers
from fmu3_helpers import H, STOP, Slave3, call_status, step_on
from fmu_helpers import python, slave
from test_fmu_steps import damaged_states

FMI_ERROR = 3


def serialized(s):
    state = s.fmu.getFMUState()
    data = s.fmu.serializeFMUState(state)
    s.fmu.freeFMUState(state)
    return data


def continued_in_a_fresh_process(tmp_path, data, t0, steps, event_mode):
    state_file, out = tmp_path / "state.bin", tmp_path / "rows.npy"
    state_file.write_bytes(data)
    args = [str(state_file), repr(t0), str(steps), str(out), "event" if event_mode else "step"]
    subprocess.run([python(), fmu3_helpers.__file__, "continue", *args], check=True)
    return np.load(out)


def test_a_state_serialized_in_step_mode_continues_in_a_fresh_process(tmp_path):
    s = Slave3()
    s.start()
    for k in range(2900):
        s.fmu.doStep(k * H, H)
    data = serialized(s)
    expected = step_on(s, 2900 * H, 400)
    s.free()
    assert np.array_equal(continued_in_a_fresh_process(tmp_path, data, 2900 * H, 400, False), expected)


def test_a_state_taken_at_an_event_in_event_mode_continues_in_a_fresh_process(tmp_path):
    s = Slave3(event_mode_used=True, early_return_allowed=True)
    s.start()
    s.fmu.updateDiscreteStates()
    s.fmu.enterStepMode()
    t, needed = 0.0, False
    while not needed:
        needed, _, _, t = s.fmu.doStep(t, (np.floor(t / H) + 1) * H - t)
    s.fmu.enterEventMode()
    before = s.outputs()
    data = serialized(s)
    expected = step_on(s, t, 400, in_event_mode=True)
    s.free()
    rows = continued_in_a_fresh_process(tmp_path, data, t, 400, True)
    assert np.array_equal(rows, expected)
    # The state was taken before the update: the contact switches in the fresh process too.
    contact = fmu3_helpers.OUTPUTS.index("contact")
    assert rows[0][contact] != before[contact]


def deserialize_status(s, data):
    """fmi3DeserializeFMUState of `data`: (status, state)."""
    state = c_void_p()
    # One spare byte, so that even the empty case passes a valid pointer.
    buffer = create_string_buffer(data, len(data) + 1)
    bytes_ = cast(buffer, POINTER(c_ubyte))
    return call_status(s.fmu.fmi3DeserializeFMUState, s.fmu.component, bytes_, len(data), byref(state)), state


def test_damaged_and_foreign_state_bytes_are_refused():
    s = Slave3()
    s.start()
    for k in range(100):
        s.fmu.doStep(k * H, H)
    data = serialized(s)
    with slave() as fmi2:
        fmi2.start(stop_time=STOP)
        fmi2.run(H, 100, 1)
        state2 = fmi2.fmu.getFMUstate()
        foreign = fmi2.fmu.serializeFMUstate(state2)
    cases = dict(damaged_states(data), **{"an FMI 2.0 state": foreign})
    for what, damaged in cases.items():
        s.messages.clear()
        status, state = deserialize_status(s, damaged)
        assert status == FMI_ERROR and state.value is None, what
        assert s.errors(), f"{what}: an error is logged"
    assert any("FMI 3.0 Co-Simulation does not have" in m[2] for m in s.errors()), s.messages
    # The instance is unharmed.
    s.fmu.doStep(100 * H, H)
    s.free()
