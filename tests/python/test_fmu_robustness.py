"""Calls an importer should not make, and many instances: every bad call returns the
documented status with a logged reason and leaves the instance usable; instances on
threads are independent; instantiating, freeing, loading and unloading do not leak or crash.

The documented behaviour (fmu/src/instance.rs): a rejected call returns fmi2Error (3), logs
why (status 3, category logStatusError) and has no effect."""

import math
import os
import threading
from ctypes import _Pointer, byref, c_char_p, c_double, c_int, c_uint, c_void_p

import numpy as np
import pytest
from fmpy.fmi2 import fmi2CoSimulation

from fmu_helpers import FMI_DISCARD, FMI_ERROR, FMI_OK, Slave, slave

H = 1 / 128


def rejected(s, function, *args, needle):
    """Calls `function` raw and checks: fmi2Error, and a logged error that names the reason."""
    s.messages.clear()
    status = s.raw(function, *args)
    assert status == FMI_ERROR, f"{function}: status {status}"
    errors = [m for st, _, m in s.messages if st == FMI_ERROR]
    assert errors, f"{function}: nothing logged"
    assert any(function in m and needle in m for m in errors), f"{function}: {errors}"


def real_array(*values):
    return (c_double * len(values))(*values)


def vr_array(*refs):
    return (c_uint * len(refs))(*refs)


def default_arguments(function, c=None):
    """The instance `c` (NULL if None), then zeros and NULLs for every other argument."""
    zeros = [None if issubclass(t, (c_void_p, c_char_p, _Pointer)) else t(0) for t in function.argtypes[1:]]
    return [c] + zeros


GETTERS = ["fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString"]
SETTERS = ["fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString"]
STATES = ["fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
          "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"]
STATUS = ["fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus"]
ALWAYS = ["fmi2SetDebugLogging", "fmi2FreeInstance", "fmi2Reset"]

# The FMI 2.0 Co-Simulation state machine (§4.2.4), written out independently of the FMU's
# table: the functions each phase allows.
ALLOWED = {
    "instantiated": ALWAYS + ["fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2SetRealInputDerivatives"]
    + SETTERS + STATES,
    "initializationMode": ALWAYS + ["fmi2ExitInitializationMode", "fmi2GetDirectionalDerivative",
                                    "fmi2SetRealInputDerivatives"] + GETTERS + SETTERS + STATES,
    "stepComplete": ALWAYS + ["fmi2Terminate", "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
                              "fmi2GetRealOutputDerivatives", "fmi2DoStep"] + GETTERS + SETTERS + STATES + STATUS,
    "terminated": ALWAYS + ["fmi2GetDirectionalDerivative", "fmi2GetRealOutputDerivatives"] + GETTERS + STATES + STATUS,
}

NO_INSTANCE = {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"}


def test_every_function_in_a_wrong_phase_is_refused_and_changes_nothing():
    with slave() as s:
        functions = {n: f for n, f in s.fmu._functions.items() if n.startswith("fmi2") and n not in NO_INSTANCE}
        assert len(functions) == 31

        def refuse_all(phase):
            for name in sorted(set(functions) - set(ALLOWED[phase])):
                rejected(s, name, *default_arguments(functions[name], s.c), needle="illegal call sequence")

        refuse_all("instantiated")
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        refuse_all("initializationMode")
        s.fmu.exitInitializationMode()
        refuse_all("stepComplete")
        s.fmu.doStep(0.0, H)
        s.fmu.terminate()
        refuse_all("terminated")
        # Readable after termination, and nothing has moved.
        assert s.fmu.getRealStatus(2) == H
        s.fmu.reset()
        refuse_all("instantiated")
        s.start()
        s.run(H, 2, 2)


def test_a_null_instance_is_refused_by_every_function():
    with slave() as s:
        functions = s.fmu._functions
        assert len([f for f in functions if f.startswith("fmi2")]) >= 34
        for name, function in functions.items():
            if name in ("fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"):
                continue
            args = default_arguments(function)
            result = function(*args)
            if name != "fmi2FreeInstance":
                assert result == FMI_ERROR, f"{name}(NULL, ...) gave {result}"
        assert functions["fmi2GetVersion"]() == b"2.0"
        assert functions["fmi2GetTypesPlatform"]() == b"default"


def test_instantiate_refuses_what_it_cannot_serve():
    with slave() as s:
        instantiate = s.fmu._functions["fmi2Instantiate"]
        guid = s.md.guid.encode()
        uri = b"file:///nowhere"
        cases = {
            "a wrong GUID": (b"x", fmi2CoSimulation, b"{00000000-0000-0000-0000-000000000000}", uri, byref(s.callbacks), 0, 0),
            # Model Exchange (0) is served too (test_fmu_me.py); 2 is no fmi2Type.
            "an unknown fmuType": (b"x", 2, guid, uri, byref(s.callbacks), 0, 0),
            "an empty name": (b"", fmi2CoSimulation, guid, uri, byref(s.callbacks), 0, 0),
            "a NULL name": (None, fmi2CoSimulation, guid, uri, byref(s.callbacks), 0, 0),
            "a NULL GUID": (b"x", fmi2CoSimulation, None, uri, byref(s.callbacks), 0, 0),
        }
        for what, args in cases.items():
            s.messages.clear()
            assert instantiate(*args) is None, what
            assert any(st == FMI_ERROR and "fmi2Instantiate" in m for st, _, m in s.messages), what
        assert instantiate(b"x", fmi2CoSimulation, guid, uri, None, 0, 0) is None, "NULL callbacks"
        # A NULL resource location is fine: the FMU has no resources.
        c = instantiate(b"x", fmi2CoSimulation, guid, None, byref(s.callbacks), 0, 0)
        assert c is not None
        s.fmu._functions["fmi2FreeInstance"](c)


def test_null_arrays_unknown_references_and_wrong_types():
    with slave() as s:
        s.start()
        vr, out = vr_array(s.vr["p_r"], s.vr["T"]), real_array(0.0, 0.0)
        rejected(s, "fmi2GetReal", s.c, None, 2, out, needle="vr[] is NULL")
        rejected(s, "fmi2GetReal", s.c, vr, 2, None, needle="value[] is NULL")
        rejected(s, "fmi2SetReal", s.c, None, 1, real_array(1.0), needle="vr[] is NULL")
        rejected(s, "fmi2SetReal", s.c, vr, 1, None, needle="value[] is NULL")
        rejected(s, "fmi2GetFMUstate", s.c, None, needle="FMUstate is NULL")
        rejected(s, "fmi2SetFMUstate", s.c, None, needle="FMUstate is NULL")
        rejected(s, "fmi2SetFMUstate", s.c, c_void_p(0x1234), needle="not an FMU state of this instance")
        rejected(s, "fmi2GetRealStatus", s.c, 2, None, needle="value is NULL")
        rejected(s, "fmi2SetDebugLogging", s.c, 1, 2, None, needle="categories[] is NULL")
        rejected(s, "fmi2SetDebugLogging", s.c, 1, 1, (c_char_p * 1)(b"logNonsense"), needle="unknown log category")
        # Nothing to read or write: NULL arrays are fine.
        assert s.raw("fmi2GetReal", s.c, None, 0, None) == FMI_OK
        assert s.raw("fmi2SetReal", s.c, None, 0, None) == FMI_OK

        rejected(s, "fmi2GetReal", s.c, vr_array(12345), 1, out, needle="unknown value reference 12345")
        rejected(s, "fmi2GetReal", s.c, vr_array(s.vr["contact"]), 1, out, needle="Integer variable")
        rejected(s, "fmi2GetInteger", s.c, vr_array(s.vr["p_r"]), 1, (c_int * 1)(), needle="Real variable")
        rejected(s, "fmi2GetBoolean", s.c, vr_array(s.vr["events"]), 1, (c_int * 1)(), needle="Integer variable")
        rejected(s, "fmi2GetString", s.c, vr_array(s.vr["p_r"]), 1, (c_char_p * 1)(), needle="Real variable")
        rejected(s, "fmi2SetReal", s.c, vr_array(s.vr["K12"]), 1, real_array(1.0), needle="cannot be set")
        rejected(s, "fmi2SetReal", s.c, vr_array(s.vr["T"]), 1, real_array(1.0), needle="cannot be set")
        # All or nothing: a bad reference after a good one sets neither.
        rejected(s, "fmi2SetReal", s.c, vr_array(s.vr["T_ext"], 999), 2, real_array(5.0, 1.0), needle="999")
        assert s.fmu.getReal([s.vr["T_ext"]]) == [0.0]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_are_refused(bad):
    with slave() as s:
        s.start()
        for name in ("p_r", "T_ext"):
            rejected(s, "fmi2SetReal", s.c, vr_array(s.vr[name]), 1, real_array(bad), needle="not a finite number")
        assert s.fmu.getReal([s.vr["p_r"], s.vr["T_ext"]]) == [1.7e5, 0.0]
        s.run(H, 2, 1)


def test_fixed_parameters_are_settable_only_before_initialization():
    with slave() as s:
        s.fmu.setupExperiment()
        rejected(s, "fmi2SetReal", s.c, vr_array(s.vr["rho_rotor"]), 1, real_array(-1.0), needle="rho_rotor")
        rejected(s, "fmi2SetInteger", s.c, vr_array(s.vr["clearance_model"]), 1, (c_int * 1)(4), needle="clearance_model")
        assert s.raw("fmi2SetReal", s.c, vr_array(s.vr["b"]), 1, real_array(0.01)) == FMI_OK
        s.fmu.enterInitializationMode()
        assert s.raw("fmi2SetReal", s.c, vr_array(s.vr["mu"]), 1, real_array(0.41)) == FMI_OK
        s.fmu.exitInitializationMode()
        rejected(s, "fmi2SetReal", s.c, vr_array(s.vr["b"]), 1, real_array(0.02), needle="only before fmi2ExitInitializationMode")
        rejected(s, "fmi2SetInteger", s.c, vr_array(s.vr["clearance_model"]), 1, (c_int * 1)(2), needle="only before")
        assert s.fmu.getReal([s.vr["b"], s.vr["mu"]]) == [0.01, 0.41]
        # Inputs stay settable.
        assert s.raw("fmi2SetReal", s.c, vr_array(s.vr["p_r"]), 1, real_array(1.0e5)) == FMI_OK


def test_bad_step_sizes_and_communication_points():
    with slave() as s:
        s.start(stop_time=1.0)
        s.run(H, 10, 10)
        t = 10 * H
        for h in (0.0, -H, math.nan, math.inf):
            rejected(s, "fmi2DoStep", s.c, t, h, 1, needle="must be a finite number > 0")
        rejected(s, "fmi2DoStep", s.c, t + 0.5, H, 1, needle="does not continue the last step")
        rejected(s, "fmi2DoStep", s.c, t - H, H, 1, needle="does not continue the last step")
        rejected(s, "fmi2DoStep", s.c, math.nan, H, 1, needle="not a finite number")
        rejected(s, "fmi2DoStep", s.c, t, 1.0, 1, needle="passes stopTime")


def test_a_final_step_that_drifts_past_stop_time_by_rounding_is_accepted():
    with slave() as s:
        s.start(stop_time=0.3)
        # An importer that adds t += h: 0.1 + 0.1 + 0.1 = 0.30000000000000004 > 0.3.
        t = 0.0
        for _ in range(3):
            assert s.raw("fmi2DoStep", s.c, t, 0.1, 1) == FMI_OK
            t += 0.1
        assert t > 0.3 and t - 0.3 < 1e-9 * 0.3
        rejected(s, "fmi2DoStep", s.c, t, H, 1, needle="passes stopTime")
        real, terminated = c_double(), c_int()
        assert s.raw("fmi2GetRealStatus", s.c, 2, byref(real)) == FMI_OK and real.value == t
        assert s.raw("fmi2GetBooleanStatus", s.c, 3, byref(terminated)) == FMI_OK and terminated.value == 0


def test_an_input_the_engine_refuses_is_refused_when_set_and_nothing_else():
    with slave() as s:
        s.start()
        s.run(H, 4, 4)
        before = s.outputs()
        rejected(s, "fmi2SetReal", s.c, vr_array(s.vr["p_r"]), 1, real_array(-1.0), needle="negative")
        assert s.outputs() == before
        assert s.fmu.getReal([s.vr["p_r"]]) == [1.7e5], "the input keeps the value in use"
        s.run(H, 4, 4, first_step=4)


def test_a_step_the_engine_cannot_finish_is_discarded_and_terminates():
    # A flywheel of 1e-13 kg·m² makes the shaft mode ≈ 2e8 rad/s: the step ends at the work
    # budget of one call instead of never returning (docs/fmi3.md, "Bounded work").
    with slave() as s:
        s.start(inertia_ratio=1e-12)
        assert s.raw("fmi2DoStep", s.c, 0.0, 1.0 / 128, 1) == FMI_DISCARD
        assert s.logged("MAX_STEPS_PER_CALL")
        terminated = c_int()
        assert s.raw("fmi2GetBooleanStatus", s.c, 3, byref(terminated)) == FMI_OK and terminated.value == 1
        rejected(s, "fmi2DoStep", s.c, 1.0 / 128, 1.0 / 128, 1, needle="")


def test_reset_gives_a_fresh_instance():
    with slave() as s:
        s.start()
        first = s.run(H, 200, 20)
        s.fmu.setReal([s.vr["T_ext"]], [3.0])
        s.run(H, 10, 10, first_step=200)
        s.fmu.reset()
        s.start()
        assert np.array_equal(s.run(H, 200, 20), first)


def single_run(results, key):
    with slave(f"thread-{key}") as s:
        s.start(stop_time=21.0)
        results[key] = s.run(H, round(21.0 / H), 1)


def test_four_instances_on_four_threads_agree_with_one():
    alone = {}
    single_run(alone, "alone")
    results = {}
    threads = [threading.Thread(target=single_run, args=(results, k)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(results) == [0, 1, 2, 3]
    for k in range(4):
        assert np.array_equal(results[k], alone["alone"]), f"thread {k}"


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_a_thousand_instantiate_free_cycles_do_not_grow_memory():
    with slave() as s:
        f = s.fmu._functions
        guid = s.md.guid.encode()

        def cycle():
            c = f["fmi2Instantiate"](b"cycle", fmi2CoSimulation, guid, None, byref(s.callbacks), 0, 0)
            assert c is not None
            assert f["fmi2SetupExperiment"](c, 0, 0.0, 0.0, 0, 0.0) == FMI_OK
            assert f["fmi2EnterInitializationMode"](c) == FMI_OK
            assert f["fmi2ExitInitializationMode"](c) == FMI_OK
            for k in range(20):
                assert f["fmi2DoStep"](c, k * H, H, 1) == FMI_OK
            # States left for fmi2FreeInstance to free.
            for _ in range(3):
                state = c_void_p()
                assert f["fmi2GetFMUstate"](c, byref(state)) == FMI_OK
            f["fmi2FreeInstance"](c)

        for _ in range(100):
            cycle()
        before = rss_bytes()
        for _ in range(1000):
            cycle()
        grown = rss_bytes() - before
        assert grown < 2 * 2**20, f"RSS grew by {grown / 2**20:.2f} MiB over 1000 cycles"


def test_repeated_load_and_unload_of_the_library():
    def load_run_unload():
        s = Slave("reload")
        s.start()
        rows = s.run(H, 64, 64)
        s.free()  # fmi2FreeInstance and dlclose
        return rows

    first = load_run_unload()
    for _ in range(10):
        load_run_unload()
    before = rss_bytes()
    for _ in range(100):
        assert np.array_equal(load_run_unload(), first)
    grown = rss_bytes() - before
    assert grown < 4 * 2**20, f"RSS grew by {grown / 2**20:.2f} MiB over 100 load/unload cycles"


def test_debug_logging_by_category():
    with slave(logging_on=False) as s:
        s.start()
        s.run(H, 768, 768)  # to 6 s, where the single-sided impacts begin
        assert not s.messages, "nothing is logged while debug logging is off"
        s.fmu.setDebugLogging(True, ["logEvents"])
        before = s.fmu.getInteger([s.vr["events"]])[0]
        s.run(H, 128, 128, first_step=768)
        switches = s.fmu.getInteger([s.vr["events"]])[0] - before
        events = [m for _, cat, m in s.messages if cat == "logEvents"]
        assert switches > 0 and len(events) >= switches, (switches, events[:3])
        assert all(st == FMI_OK for st, _, _ in s.messages)
        assert not [m for _, cat, m in s.messages if cat == "logCalls"], "logCalls stays off"
        s.messages.clear()
        s.fmu.setDebugLogging(True, [])  # all categories
        s.run(H, 1, 1, first_step=896)
        assert any(cat == "logCalls" and m == "fmi2DoStep" for _, cat, m in s.messages)
        s.fmu.setDebugLogging(False, [])
        s.messages.clear()
        s.run(H, 64, 64, first_step=897)
        assert not s.messages
