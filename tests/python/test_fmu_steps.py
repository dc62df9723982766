"""Stepping contracts: outputs do not depend on the communication step, an FMU state rolls
back bit-identically (also through bytes into a fresh process), and damaged bytes are
refused with fmi2Error."""

import struct
import subprocess
import zlib
from ctypes import byref, c_void_p, create_string_buffer

import numpy as np

import fmu_helpers
from fmu_helpers import FMI_ERROR, OUTPUTS, python, slave

STOP = 21.0


def sampled(h, sample_period):
    """The default stop to STOP s in doSteps of h, sampled every sample_period (a multiple of h)."""
    every = round(sample_period / h)
    assert abs(every * h - sample_period) < 1e-12
    with slave() as s:
        s.start(stop_time=STOP)
        return s.run(h, round(STOP / h), every)


def assert_same_outputs(a, b, of_scale):
    """Every output within `of_scale` times its largest magnitude (0: bit for bit)."""
    assert a.shape == b.shape
    np.testing.assert_allclose(a[:, 0], b[:, 0], rtol=1e-12, atol=0)
    for j, name in enumerate(OUTPUTS, start=1):
        if of_scale == 0:
            assert a[:, j].tobytes() == b[:, j].tobytes(), f"{name}: not bit-identical"
            continue
        scale = max(np.max(np.abs(a[:, j])), np.finfo(float).tiny)
        worst = np.max(np.abs(a[:, j] - b[:, j]))
        assert worst <= of_scale * scale, f"{name}: differs by {worst:.3g} (scale {scale:.3g})"
    events = OUTPUTS.index("events") + 1
    assert np.array_equal(a[:, events], b[:, events]), "contact switch counts"


def test_binary_steps_give_bit_identical_outputs():
    # README, "Events inside every step": h = 1/128, 1/1024, 2^-11 s bit-identical.
    coarse = sampled(1 / 128, 1 / 128)
    assert_same_outputs(coarse, sampled(1 / 1024, 1 / 128), of_scale=0)
    assert_same_outputs(coarse, sampled(2.0**-11, 1 / 128), of_scale=0)
    assert coarse[-1, OUTPUTS.index("events") + 1] >= 225


def test_decimal_steps_give_the_same_outputs():
    # README: 1e-2 vs 1e-3 s within 6e-13 of scale (measured 5.7e-13, on dtv).
    assert_same_outputs(sampled(1e-2, 1e-2), sampled(1e-3, 1e-2), of_scale=6e-13)


H = 1 / 256


def test_a_start_time_shifts_the_experiment_and_nothing_else():
    with slave() as s:
        s.start(stop_time=STOP)
        from_zero = s.run(H, 512, 8)
    start = 1000.0  # a multiple of H: the communication points stay exact
    with slave() as s:
        s.fmu.setupExperiment(startTime=start, stopTime=start + STOP)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        shifted = np.array([[(k + 1) * H + start] + s.run_step(start + k * H, H) for k in range(512)])[7::8]
    np.testing.assert_array_equal(shifted[:, 1:], from_zero[:, 1:])
    np.testing.assert_array_equal(shifted[:, 0] - start, from_zero[:, 0])


def test_rollback_is_bit_identical():
    with slave() as s:
        s.start(stop_time=STOP)
        s.run(H, 1400, 1)  # to 5.47 s, inside the single-sided impacts
        state = s.fmu.getFMUstate()
        first = s.run(H, 512, 1, first_step=1400)
        s.fmu.setFMUstate(state)
        again = s.run(H, 512, 1, first_step=1400)
        # The same handle can be overwritten and used again.
        s.fmu.fmi2GetFMUstate(s.c, state)
        s.fmu.setFMUstate(state)
        s.fmu.freeFMUstate(state)
        third = s.run(H, 10, 1, first_step=1912)
    assert np.array_equal(first, again)
    assert first[:, OUTPUTS.index("events") + 1][-1] > first[:, OUTPUTS.index("events") + 1][0], "events inside the rollback"
    with slave() as s:
        s.start(stop_time=STOP)
        straight = s.run(H, 1922, 1)
    assert np.array_equal(straight[1400:1912], first)
    assert np.array_equal(straight[1912:], third)


def serialized_at(step):
    with slave() as s:
        s.start(stop_time=STOP)
        s.run(H, step, 1)
        state = s.fmu.getFMUstate()
        data = s.fmu.serializeFMUstate(state)
        s.fmu.freeFMUstate(state)
        return data, s.run(H, 400, 1, first_step=step)


def test_state_serialized_here_continues_bit_identically_in_a_fresh_process(tmp_path):
    data, expected = serialized_at(2900)
    state_file, out = tmp_path / "state.bin", tmp_path / "rows.npy"
    state_file.write_bytes(data)
    helper = fmu_helpers.__file__
    subprocess.run([python(), helper, "continue", str(state_file), repr(H), "2900", "400", str(out)], check=True)
    assert np.array_equal(np.load(out), expected)


def fnv1a64(data):
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


# Layout of fmu/src/state.rs: magic 8, version 4, phase 1, flags 1, six f64, engine length 8.
ENGINE_AT = 8 + 4 + 2 + 6 * 8 + 8


def with_crc(body):
    return body + struct.pack("<I", zlib.crc32(body))


def damaged_states(data):
    body = data[:-4]
    wrong_version = bytearray(data)
    wrong_version[8] += 1
    # The engine's own version behind its magic, with both checksums made consistent again.
    engine = bytearray(body[ENGINE_AT:-8])
    engine[8] += 1
    engine += struct.pack("<Q", fnv1a64(engine))
    wrong_engine_version = with_crc(body[:ENGINE_AT] + bytes(engine))
    rng = np.random.default_rng(7)
    return {
        "empty": b"",
        "garbage": rng.integers(0, 256, 5000, dtype=np.uint8).tobytes(),
        "truncated": data[: len(data) // 2],
        "one byte short": data[:-1],
        "bit flip": data[:100] + bytes([data[100] ^ 1]) + data[101:],
        "wrong version": bytes(wrong_version),
        "wrong engine version": wrong_engine_version,
        "right checksum, garbage inside": with_crc(body[:ENGINE_AT] + rng.integers(0, 256, len(body) - ENGINE_AT, dtype=np.uint8).tobytes()),
    }


def test_damaged_state_bytes_are_refused_with_fmi2Error():
    data, _ = serialized_at(100)
    with slave() as s:
        s.start(stop_time=STOP)
        for what, damaged in damaged_states(data).items():
            s.messages.clear()
            state = c_void_p()
            # One spare byte, so that even the empty case passes a valid pointer.
            buffer = create_string_buffer(damaged, len(damaged) + 1)
            status = s.raw("fmi2DeSerializeFMUstate", s.c, buffer, len(damaged), byref(state))
            assert status == FMI_ERROR, what
            assert state.value is None, what
            assert [m for m in s.messages if m[0] == FMI_ERROR], f"{what}: an error is logged"
            if "version" in what:
                assert s.logged("version"), f"{what}: the version is named: {s.messages}"
        # The instance is unharmed.
        s.run(H, 10, 1, first_step=0)
