"""The STFT of `brake-corner analyze --stft` against scipy.signal.ShortTimeFFT.

Frame convention (src/analysis/stft.rs): frames lie fully inside the signal, frame k covers
samples k*hop .. k*hop + N and is stamped at its centre sample k*hop + N//2. ShortTimeFFT's
slice p starts at sample p*hop - N//2 + k_offset, so k_offset = N//2 with p in
[0, (len - N)//hop + 1) gives the same frames (and its phase_shift = 0 default the same
centre-referenced phase). The binary writes the single-sided amplitude (2|X|/sum(w), DC and Nyquist |X|/sum(w)),
which is ShortTimeFFT's fft_mode='onesided2X' with scale_to='magnitude'.
"""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import ShortTimeFFT, get_window

REPO = Path(__file__).resolve().parents[2]
SAMPLE_RATE = 4096.0


@pytest.fixture(scope="module")
def binary() -> Path:
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    exe = target / "release" / "brake-corner"
    if shutil.which("cargo"):
        # A no-op when the binary is current; builds it when absent or stale.
        subprocess.run(["cargo", "build", "--release", "-p", "brake-corner"], cwd=REPO, check=True)
    if not exe.exists():
        pytest.fail(f"{exe} is missing and cargo is not available to build it")
    return exe


def run_down_csv(path: Path, seconds: float) -> np.ndarray:
    """A 1050 -> 900 rev/min run-down with orders 1..5, an offset and noise, written by numpy."""
    t = np.arange(int(seconds * SAMPLE_RATE)) / SAMPLE_RATE
    rpm = 1050.0 - 30.0 * t
    theta = np.pi / 30.0 * (1050.0 * t - 15.0 * t * t)
    x = 2.0 + sum(a * np.sin(n * theta + p) for n, a, p in zip(range(1, 6), [1, 0.7, 0.45, 0.3, 0.2], [0.3, -1.2, 2, -2.6, 0.9]))
    x += np.random.default_rng(4).normal(0.0, 0.003, t.size)
    # numpy's default header prefix "# " is part of the dialect the reader accepts.
    np.savetxt(path, np.column_stack([t, x, rpm * np.pi / 30.0]), delimiter=",", fmt="%.17g", header="time,T_norm,omega1")
    return x


@pytest.mark.parametrize(
    "window_len, hop, shape",
    [(4096, 98, "hamming"), (1001, 37, "hann"), (256, 256, "boxcar")],
)
def test_stft_matches_scipy(binary, tmp_path, window_len, hop, shape):
    x = run_down_csv(tmp_path / "signal.csv", 5.0)
    out = tmp_path / "stft.csv"
    names = {"hamming": "hamming", "hann": "hann", "boxcar": "rectangular"}
    subprocess.run(
        [binary, "analyze", tmp_path / "signal.csv", "--window", str(window_len), "--hop", str(hop),
         "--window-shape", names[shape], "--stft", out],
        check=True, capture_output=True,
    )
    written = np.loadtxt(out, delimiter=",", skiprows=1)

    window = get_window(shape, window_len)  # periodic (fftbins=True)
    sft = ShortTimeFFT(window, hop, SAMPLE_RATE, fft_mode="onesided2X", mfft=window_len, scale_to="magnitude")
    frames = (x.size - window_len) // hop + 1
    reference = np.abs(sft.stft(x, p0=0, p1=frames, k_offset=window_len // 2)).T  # (frames, bins)

    bins = window_len // 2 + 1
    assert written.shape == (frames * bins, 4)
    time, frequency, magnitude, db = (written[:, i].reshape(frames, bins) for i in range(4))
    np.testing.assert_allclose(time[:, 0], sft.t(x.size, 0, frames, k_offset=window_len // 2), rtol=0, atol=1e-12)
    np.testing.assert_allclose(frequency[0], sft.f, rtol=0, atol=1e-9)
    difference = np.max(np.abs(magnitude - reference)) / np.max(reference)
    print(f"N={window_len} hop={hop} {shape}: max |difference| / max magnitude = {difference:.2e}")
    assert difference < 1e-9
    np.testing.assert_allclose(db, 20 * np.log10(np.maximum(magnitude, 1e-300)), rtol=0, atol=1e-9)
