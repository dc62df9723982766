"""A call-sequence fuzzer over the Co-Simulation and Model Exchange faces of both archives:
random sequences of FMI calls with any arguments (unknown value references, NaN, infinities,
huge and negative times and step sizes, wrong counts, NULL outputs, garbage FMU states) after a
valid instantiation. The FMU must neither crash, hang nor return fmiFatal: every call returns
OK, Warning, Discard or Error (tests/python/test_fmu_fuzz.py runs each sequence in a child
process with a timeout).

    python fmu_fuzz.py fmi2|fmi3 cs|me SEED LENGTH

runs one sequence (the seed decides every call) and exits 0, or 10 when a call returned fmiFatal;
it prints the calls it made on stderr when asked (FUZZ_VERBOSE=1).
"""

import math
import os
import random
import sys
from ctypes import byref, c_bool, c_char, c_double, c_int, c_int32, c_size_t, c_uint, c_uint8, c_void_p

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from fmu_helpers import built_fmu
from fmu3_helpers import built_fmu3

FATAL = 4

NUMBERS = [0.0, 1.0, -1.0, 2.0 ** -11, 0.5, 21.0, 1e-9, 1e6, 1e12, 9.0e15, 1e300, -1e300, 5e-324,
           math.nan, math.inf, -math.inf, 1.5e5, 0.006981317007977318, 20.1971]


class Fuzz:
    def __init__(self, version, interface, seed):
        self.rng = random.Random(seed)
        self.version, self.interface = version, interface
        path = built_fmu() if version == "fmi2" else built_fmu3()
        self.md = read_model_description(str(path))
        self.unzipped = extract(str(path))
        self.kinds = {}
        for v in self.md.modelVariables:
            self.kinds.setdefault(v.type, []).append(v.valueReference)
        self.vrs = [v.valueReference for v in self.md.modelVariables]
        self.states = []
        self.calls = []

    # ---- random arguments ------------------------------------------------------------------

    def number(self):
        r = self.rng.random()
        if r < 0.6:
            return self.rng.choice(NUMBERS)
        if r < 0.8:
            return self.rng.uniform(-30.0, 30.0)
        return self.rng.uniform(0.0, 1.0) * 10.0 ** self.rng.randint(-12, 12)

    def time_and_step(self):
        """A communication point (mostly the current time) and a step size."""
        t = self.now if self.rng.random() < 0.8 else self.number()
        h = self.rng.choice([2.0 ** -11, 2.0 ** -14, 0.01, 1.0, 1e6, 1e12]) if self.rng.random() < 0.7 else self.number()
        return t, h

    def refs(self, kind):
        """1–4 value references: mostly of `kind`, sometimes of any variable or unknown."""
        n = self.rng.randint(0, 4)
        out = []
        for _ in range(n):
            r = self.rng.random()
            if r < 0.7 and self.kinds.get(kind):
                out.append(self.rng.choice(self.kinds[kind]))
            elif r < 0.9:
                out.append(self.rng.choice(self.vrs))
            else:
                out.append(self.rng.choice([9999, 4096, 4103, 2 ** 32 - 1, 200, 65535]))
        return out

    def vr_array(self, refs):
        return (c_uint * max(len(refs), 1))(*refs)

    # ---- the sequence ------------------------------------------------------------------------

    def instantiate(self):
        cls = {("fmi2", "cs"): FMU2Slave, ("fmi2", "me"): FMU2Model,
               ("fmi3", "cs"): FMU3Slave, ("fmi3", "me"): FMU3Model}[(self.version, self.interface)]
        identifier = (self.md.coSimulation if self.interface == "cs" else self.md.modelExchange).modelIdentifier
        self.fmu = cls(guid=self.md.guid, unzipDirectory=self.unzipped, modelIdentifier=identifier,
                       instanceName="fuzz")
        logging_on = self.rng.random() < 0.5

        def log(*_):
            pass

        if self.version == "fmi2":
            self.fmu.instantiate(loggingOn=logging_on)
        elif self.interface == "cs":
            self.fmu.instantiate(loggingOn=logging_on, eventModeUsed=self.rng.random() < 0.5,
                                 earlyReturnAllowed=self.rng.random() < 0.5, logMessage=log)
        else:
            self.fmu.instantiate(loggingOn=logging_on, logMessage=log)
        self.c = self.fmu.component
        self.f = self.fmu._functions
        self.now = 0.0

    def call(self, name, *args):
        self.calls.append(f"{name}{tuple(a if isinstance(a, (int, float, bool)) else type(a).__name__ for a in args)}")
        if os.environ.get("FUZZ_VERBOSE"):
            print(self.calls[-1], file=sys.stderr, flush=True)
        status = self.f[name](self.c, *args)
        if status == FATAL:
            print(f"fmiFatal from {self.calls[-1]} after {self.calls[:-1]}", file=sys.stderr)
            sys.exit(10)
        return status

    def run(self, length):
        self.instantiate()
        ops = self.operations()
        for _ in range(length):
            name, op = self.rng.choice(ops)
            op()
        # Freed last: calls on a freed instance are the importer's undefined behaviour.
        self.f[self.p + "FreeInstance"](self.c)

    @property
    def p(self):
        return self.version

    def operations(self):
        v2 = self.version == "fmi2"
        ops = [
            ("init", self.op_setup), ("enterInit", lambda: self.call(self.p + "EnterInitializationMode", *self.init_args())),
            ("exitInit", lambda: self.call(self.p + "ExitInitializationMode")),
            ("terminate", lambda: self.call(self.p + "Terminate")), ("reset", self.op_reset),
            ("getReal", lambda: self.op_get("Real" if v2 else "Float64", c_double)),
            ("getInt", lambda: self.op_get("Integer" if v2 else "Int32", c_int if v2 else c_int32)),
            ("getBool", lambda: self.op_get("Boolean", c_int if v2 else c_bool)),
            ("setReal", lambda: self.op_set("Real" if v2 else "Float64", c_double, self.number)),
            ("setInt", lambda: self.op_set("Integer" if v2 else "Int32", c_int if v2 else c_int32,
                                           lambda: self.rng.choice([0, 1, -1, 2, 7, 2 ** 31 - 1]))),
            ("setBool", lambda: self.op_set("Boolean", c_int if v2 else c_bool, lambda: self.rng.random() < 0.5)),
            ("state", self.op_state),
        ]
        if self.interface == "cs":
            ops += [("doStep", self.op_step)] * 4
            if v2:
                ops.append(("status", self.op_status))
            else:
                ops += [("eventMode", lambda: self.call("fmi3EnterEventMode")),
                        ("stepMode", lambda: self.call("fmi3EnterStepMode")),
                        ("update", self.op_update)]
        else:
            ops += [("setTime", lambda: self.call(self.p + "SetTime", c_double(self.number()))),
                    ("states", self.op_states), ("derivatives", lambda: self.op_vector("Derivatives" if v2 else "ContinuousStateDerivatives")),
                    ("indicators", lambda: self.op_vector("EventIndicators")),
                    ("getStates", lambda: self.op_vector("ContinuousStates")),
                    ("nominals", lambda: self.op_vector("NominalsOfContinuousStates")),
                    ("eventMode", lambda: self.call(self.p + "EnterEventMode")),
                    ("ctMode", lambda: self.call(self.p + "EnterContinuousTimeMode")),
                    ("completed", self.op_completed), ("update", self.op_update)]
            ops += [("states", self.op_states)] * 2
        return ops

    def init_args(self):
        if self.version == "fmi2":
            return ()
        return (c_bool(self.rng.random() < 0.5), c_double(self.number()), c_double(self.number()),
                c_bool(self.rng.random() < 0.5), c_double(self.number()))

    def op_setup(self):
        if self.version == "fmi2":
            self.call("fmi2SetupExperiment", c_int(self.rng.random() < 0.5), c_double(self.number()),
                      c_double(self.number() if self.rng.random() < 0.3 else 0.0), c_int(self.rng.random() < 0.5),
                      c_double(self.number()))
        else:
            self.call("fmi3EnterInitializationMode", *self.init_args())

    def op_reset(self):
        self.call(self.p + "Reset")
        self.now = 0.0

    def op_get(self, kind, ctype):
        refs = self.refs(kind)
        n = len(refs)
        values = (ctype * max(n, 1))()
        name = f"{self.p}Get{kind}"
        if self.version == "fmi2":
            self.call(name, self.vr_array(refs), c_size_t(n), values)
        else:
            self.call(name, self.vr_array(refs), c_size_t(n), values, c_size_t(n if self.rng.random() < 0.9 else n + 1))

    def op_set(self, kind, ctype, value):
        refs = self.refs(kind)
        n = len(refs)
        values = (ctype * max(n, 1))(*[value() for _ in range(n)])
        name = f"{self.p}Set{kind}"
        if self.version == "fmi2":
            self.call(name, self.vr_array(refs), c_size_t(n), values)
        else:
            self.call(name, self.vr_array(refs), c_size_t(n), values, c_size_t(n))

    def op_step(self):
        t, h = self.time_and_step()
        if self.version == "fmi2":
            status = self.call("fmi2DoStep", c_double(t), c_double(h), c_int(self.rng.random() < 0.5))
            if status <= 1:
                self.now = t + h
        else:
            flags = [c_bool() for _ in range(3)]
            last = c_double()
            status = self.call("fmi3DoStep", c_double(t), c_double(h), c_bool(self.rng.random() < 0.5),
                               *[byref(x) for x in flags], byref(last))
            if status <= 1:
                self.now = last.value

    def op_status(self):
        kind = c_int(self.rng.choice([0, 1, 2, 3, 4, 7]))
        name, ctype = self.rng.choice([("fmi2GetStatus", c_int), ("fmi2GetRealStatus", c_double),
                                       ("fmi2GetIntegerStatus", c_int), ("fmi2GetBooleanStatus", c_int)])
        value = ctype()
        self.call(name, kind, byref(value))
        if name == "fmi2GetRealStatus" and kind.value == 2 and math.isfinite(value.value):
            self.now = value.value

    def op_update(self):
        if self.version == "fmi2":
            from fmpy.fmi2 import fmi2EventInfo
            info = fmi2EventInfo()
            self.call("fmi2NewDiscreteStates", byref(info))
        else:
            flags = [c_bool() for _ in range(5)]
            t = c_double()
            self.call("fmi3UpdateDiscreteStates", *[byref(x) for x in flags], byref(t))

    def op_completed(self):
        a, b = (c_int(), c_int()) if self.version == "fmi2" else (c_bool(), c_bool())
        self.call(self.p + "CompletedIntegratorStep", (c_int if self.version == "fmi2" else c_bool)(1), byref(a), byref(b))

    def op_states(self):
        n = self.rng.choice([4, 4, 4, 3, 5, 0])
        x = (c_double * 8)(*[self.number() if self.rng.random() < 0.5 else self.rng.uniform(-1, 1) for _ in range(8)])
        self.call(self.p + "SetContinuousStates", x, c_size_t(n))

    def op_vector(self, what):
        n = self.rng.choice([4, 6, 4, 6, 0, 3, 7])
        x = (c_double * 8)()
        self.call(f"{self.p}Get{what}", x, c_size_t(n))

    def op_state(self):
        p = self.p
        r = self.rng.random()
        state = c_void_p()
        S = "FMUstate" if self.version == "fmi2" else "FMUState"
        if r < 0.3 or not self.states:
            if self.call(f"{p}Get{S}", byref(state)) == 0:
                self.states.append(state)
        elif r < 0.5:
            self.call(f"{p}Set{S}", self.rng.choice(self.states))
        elif r < 0.6:
            state = self.states.pop(self.rng.randrange(len(self.states)))
            self.call(f"{p}Free{S}", byref(state))
        else:
            s = self.rng.choice(self.states)
            size = c_size_t()
            if self.call(f"{p}Serialized{S}Size", s, byref(size)) != 0:
                return
            byte = c_char if self.version == "fmi2" else c_uint8
            data = (byte * max(size.value, 1))()
            if self.call(f"{p}Serialize{S}", s, data, size) != 0:
                return
            raw = bytearray(bytes(data))
            if raw and self.rng.random() < 0.5:
                # Damage it: a flipped byte, or cut short.
                if self.rng.random() < 0.5:
                    raw[self.rng.randrange(len(raw))] ^= 1 << self.rng.randrange(8)
                else:
                    raw = raw[: self.rng.randrange(len(raw))]
            buffer = (byte * max(len(raw), 1)).from_buffer(bytearray(raw) if raw else bytearray(1))
            name = f"{p}DeSerialize{S}" if self.version == "fmi2" else f"{p}Deserialize{S}"
            new = c_void_p()
            if self.call(name, buffer, c_size_t(len(raw)), byref(new)) == 0:
                self.states.append(new)


if __name__ == "__main__":
    version, interface, seed, length = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    Fuzz(version, interface, seed).run(length)
