"""The FMI 2.0 Model Exchange face call by call (docs/model-exchange.md): the state machine in
every phase an importer can reach, the rule at a boundary, the state change when the rotor
sticks, a state set outside the mode's region, and bad calls (fmi2Error with a log line)."""

from contextlib import contextmanager
from ctypes import byref, c_double, c_int, c_uint, c_void_p

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Model, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2EventInfo
from fmpy.logging import addLoggerProxy

from fmu_helpers import FMI_ERROR, FMI_OK, unzipped, value_references

NX, NZ = 4, 6
THETA1, DELTA, OMEGA1, OMEGA2 = range(NX)
HYSTERESIS = 1e-9  # brake_corner::model::modes::HYSTERESIS


def doubles(n_or_values):
    values = [0.0] * n_or_values if isinstance(n_or_values, int) else list(n_or_values)
    return (c_double * len(values))(*values)


class Model:
    """One Model Exchange instance through fmpy's low-level FMU2Model, its log in `messages`."""

    def __init__(self, logging_on=False):
        unzipdir, md = unzipped()
        self.vr = value_references()
        self.messages = []
        self.fmu = FMU2Model(
            guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me"
        )
        self._logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.messages.append(msg.decode()))
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        addLoggerProxy(byref(self.callbacks))
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        self.c = self.fmu.component

    def raw(self, function, *args):
        if function not in self.fmu._functions:
            # A Co-Simulation function, which fmpy's Model Exchange class does not bind.
            symbol = getattr(self.fmu.dll, function)
            symbol.argtypes, symbol.restype = [c_void_p, c_double, c_double, c_int], c_uint
            return symbol(self.c, *args)
        return self.fmu._functions[function](self.c, *args)

    def refused(self, function, *args, needle):
        self.messages.clear()
        assert self.raw(function, *args) == FMI_ERROR, function
        assert any(function in m and needle in m for m in self.messages), (function, needle, self.messages)

    def initialize(self):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def event_iteration(self):
        """fmi2NewDiscreteStates until no switch is due; the event infos."""
        infos = []
        while True:
            info = fmi2EventInfo()
            assert self.raw("fmi2NewDiscreteStates", byref(info)) == FMI_OK, self.messages
            infos.append(info)
            if not info.newDiscreteStatesNeeded:
                return infos

    def vector(self, function, n):
        out = doubles(n)
        assert self.raw(function, out, n) == FMI_OK, self.messages
        return np.array(out[:])

    def states(self):
        return self.vector("fmi2GetContinuousStates", NX)

    def set_states(self, x):
        assert self.raw("fmi2SetContinuousStates", doubles(x), NX) == FMI_OK, self.messages

    def indicators(self):
        return self.vector("fmi2GetEventIndicators", NZ)

    def real(self, name):
        return self.fmu.getReal([self.vr[name]])[0]

    def integer(self, name):
        return self.fmu.getInteger([self.vr[name]])[0]


@contextmanager
def model(logging_on=False):
    m = Model(logging_on)
    try:
        yield m
    finally:
        m.fmu.fmi2FreeInstance(m.c)
        m.fmu.freeLibrary()


def in_continuous_time(m):
    m.initialize()
    m.event_iteration()
    m.fmu.enterContinuousTimeMode()
    return m


def test_the_state_machine_in_every_reachable_phase():
    x = doubles(NX)
    with model() as m:
        # instantiated
        m.refused("fmi2GetDerivatives", x, NX, needle="not allowed in phase instantiated")
        m.refused("fmi2EnterEventMode", needle="not allowed in phase instantiated")
        m.refused("fmi2DoStep", c_double(0.0), c_double(0.1), c_int(1), needle="not a function of FMI 2.0 Model Exchange")
        m.refused("fmi2GetFMUstate", byref(c_void_p()), needle="FMU states of a Model Exchange instance are not provided")
        m.fmu.setupExperiment(startTime=0.0)
        m.fmu.enterInitializationMode()
        # initializationMode: states and derivatives are initial unknowns
        assert m.states()[OMEGA1] > 0
        m.refused("fmi2NewDiscreteStates", byref(fmi2EventInfo()), needle="not allowed in phase initializationMode")
        m.fmu.exitInitializationMode()
        # eventMode
        m.refused("fmi2SetContinuousStates", x, NX, needle="not allowed in phase eventMode")
        m.refused("fmi2SetTime", c_double(0.0), needle="only for an FMU without continuous states")
        m.refused("fmi2CompletedIntegratorStep", c_int(1), byref(c_int()), byref(c_int()), needle="eventMode")
        assert not m.event_iteration()[-1].newDiscreteStatesNeeded
        m.fmu.enterContinuousTimeMode()
        # continuousTimeMode
        m.refused("fmi2NewDiscreteStates", byref(fmi2EventInfo()), needle="not allowed in phase continuousTimeMode")
        m.refused("fmi2EnterContinuousTimeMode", needle="continuousTimeMode")
        assert m.fmu.completedIntegratorStep() == (False, False)
        m.fmu.enterEventMode()
        m.fmu.enterContinuousTimeMode()
        m.fmu.terminate()
        # terminated: values readable, nothing to integrate
        assert m.states()[OMEGA1] > 0
        m.refused("fmi2SetTime", c_double(1.0), needle="not allowed in phase terminated")


def test_bad_arguments_are_fmi2_error_with_a_reason_and_change_nothing():
    with model() as m:
        in_continuous_time(m)
        before = m.states()
        m.refused("fmi2SetContinuousStates", doubles(3), 3, needle="3 values for the 4 continuous states the model description declares")
        m.refused("fmi2SetContinuousStates", None, NX, needle="x[] is NULL")
        m.refused("fmi2SetContinuousStates", doubles([0, float("nan"), 0, 0]), NX, needle="x[1] = NaN")
        m.refused("fmi2GetEventIndicators", doubles(5), 5, needle="5 values for the 6 event indicators")
        m.refused("fmi2GetDerivatives", None, NX, needle="values[] is NULL")
        m.refused("fmi2SetTime", c_double(float("inf")), needle="must be a finite number")
        m.refused("fmi2SetTime", c_double(-1.0), needle=">= startTime 0")
        m.refused("fmi2SetReal", (c_uint * 1)(m.vr["b"]), 1, doubles([0.01]), needle="can be set only before")
        m.refused("fmi2GetFMUstate", byref(c_void_p()), needle="no FMU state can be taken")
        assert np.array_equal(m.states(), before)
        # The instance goes on after every refusal.
        m.set_states(before)
        assert m.fmu.completedIntegratorStep() == (False, False)


def test_modes_change_only_in_event_mode_and_a_state_outside_its_region_keeps_its_mode_until_then():
    with model(logging_on=True) as m:
        in_continuous_time(m)
        b = m.real("b")
        x = m.states()
        assert m.integer("contact") == 0
        x[DELTA] = -1.5 * b  # deep in the −b contact, while the mode is free flight
        m.set_states(x)
        # The free flight's equations still: no shaft torque on the flywheel, only its drag.
        assert m.vector("fmi2GetDerivatives", NX)[OMEGA2] == pytest.approx(-m.real("Td") / m.real("I2"), rel=1e-12)
        assert m.integer("contact") == 0 and m.indicators()[0] < 0
        m.fmu.enterEventMode()
        infos = m.event_iteration()
        assert m.integer("contact") == -1 and m.integer("events") == 1
        assert any("EnterNegativeContact" in message for message in m.messages), "logEvents, as Co-Simulation"
        assert not infos[0].valuesOfContinuousStatesChanged, "a contact switch leaves δ where it is"
        assert np.array_equal(m.states(), x)
        assert np.all(m.indicators() >= HYSTERESIS)


@pytest.mark.parametrize("past", [0.5, 2.0])
def test_a_root_just_either_side_of_the_indicators_zero_switches_once_and_cannot_stall(past):
    """The indicator crosses zero HYSTERESIS past the boundary; Event Mode switches from the
    boundary on. A root located inside the band (indicator still > 0) or beyond it switches, and
    the new mode's indicators start above the band: the same root is not found again."""
    with model() as m:
        in_continuous_time(m)
        b = m.real("b")
        x = m.states()
        x[DELTA] = -b * (1 + past * HYSTERESIS)
        m.set_states(x)
        assert (m.indicators()[0] > 0) == (past < 1)
        m.fmu.enterEventMode()
        assert len(m.event_iteration()) == 1
        assert m.integer("contact") == -1
        assert np.all(m.indicators() >= HYSTERESIS)
        m.fmu.enterContinuousTimeMode()
        # A second event at the same state switches nothing.
        m.fmu.enterEventMode()
        m.event_iteration()
        assert (m.integer("contact"), m.integer("events")) == (-1, 1)
        # Just inside the clearance, short of the boundary: no switch.
        m.fmu.enterContinuousTimeMode()
        x[DELTA] = -b * (1 - 0.5 * HYSTERESIS)
        m.set_states(x)
        m.fmu.enterEventMode()
        m.event_iteration()
        assert m.integer("contact") == 0, "back in free flight: the rotor left the −b contact"


def test_the_rotor_sticking_sets_its_speed_to_zero_and_says_so():
    with model() as m:
        in_continuous_time(m)
        x = m.states()
        x[OMEGA1] = -1e-6  # a sliding rotor (forward) just past its standstill
        m.set_states(x)
        assert m.indicators()[2] < 0
        m.fmu.enterEventMode()
        infos = m.event_iteration()
        assert infos[0].valuesOfContinuousStatesChanged and not infos[0].nominalsOfContinuousStatesChanged
        assert m.states()[OMEGA1] == 0.0
        assert m.fmu.getBoolean([m.vr["stuck"]])[0]
        derivatives = m.vector("fmi2GetDerivatives", NX)
        assert derivatives[THETA1] == 0.0 and derivatives[OMEGA1] == 0.0, "held at rest"
        # Held by the pads: both break-away margins above the band.
        assert np.all(m.indicators()[2:4] > HYSTERESIS)
