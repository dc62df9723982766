"""Order tracks with scipy's ShortTimeFFT plus the same band integration in numpy: the
reference that `cargo bench --bench orders` times against the Rust tracker.

usage: orders_scipy.py SIGNAL.f64 OUT.f64 SAMPLE_RATE WINDOW HOP ORDERS BANDWIDTH_HZ

SIGNAL.f64 holds (signal, speed [rad/s]) pairs as little-endian f64, sample i at i/SAMPLE_RATE.
OUT.f64 receives one row per frame: time, rpm, amplitude[1..ORDERS], phase[1..ORDERS].
Prints one JSON line: compute seconds, frames, peak resident memory.

Same method as src/analysis/orders.rs: frames fully inside the signal (k_offset = N//2),
periodic Hamming window, the frame mean removed, band = bins within ±BANDWIDTH/2 of n*f1 with
f1 the frame-mean speed / 2π, amplitude sqrt(4E / (N Σw²)), phase of the band's complex sum
+ π/2 − n·θ1(centre) with θ1 the trapezoidal integral of the speed.
"""

import json
import resource
import sys
import time

import numpy as np
from scipy.signal import ShortTimeFFT, get_window

FRAMES_PER_CHUNK = 512  # bounds the complex STFT block to (N/2+1) x 512 values


def order_tracks(x, speed, fs, n_win, hop, orders, bandwidth):
    window = get_window("hamming", n_win)
    sft = ShortTimeFFT(window, hop, fs, fft_mode="onesided", mfft=n_win, scale_to=None)
    mid = n_win // 2
    frames = (x.size - n_win) // hop + 1
    # Spectrum of the window alone (centre-referenced like the frames): removing the frame
    # mean m from the signal removes m * this from the frame's spectrum.
    window_spectrum = np.fft.rfft(np.roll(window, -mid))
    to_amplitude = 4.0 / (n_win * np.sum(window**2))
    bin_hz = fs / n_win

    cumulative_x = np.concatenate([[0.0], np.cumsum(x)])
    cumulative_speed = np.concatenate([[0.0], np.cumsum(speed)])
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) / fs)])
    order_numbers = np.arange(1, orders + 1)

    rows = []
    for p0 in range(0, frames, FRAMES_PER_CHUNK):
        p1 = min(p0 + FRAMES_PER_CHUNK, frames)
        starts = np.arange(p0, p1) * hop
        mean_x = (cumulative_x[starts + n_win] - cumulative_x[starts]) / n_win
        mean_speed = (cumulative_speed[starts + n_win] - cumulative_speed[starts]) / n_win
        spectrum = sft.stft(x, p0=p0, p1=p1, k_offset=mid).T  # (frames, bins)
        spectrum -= mean_x[:, None] * window_spectrum[None, :]

        # Band sums through cumulative sums over the bins: E = C[last+1] - C[first].
        energy = np.concatenate([np.zeros((p1 - p0, 1)), np.cumsum(np.abs(spectrum) ** 2, axis=1)], axis=1)
        total = np.concatenate([np.zeros((p1 - p0, 1), complex), np.cumsum(spectrum, axis=1)], axis=1)
        centre = order_numbers[None, :] * (mean_speed / (2 * np.pi))[:, None]
        first = np.clip(np.ceil((centre - bandwidth / 2) / bin_hz), 0, n_win // 2 + 1).astype(int)
        last = np.clip(np.floor((centre + bandwidth / 2) / bin_hz), -1, n_win // 2).astype(int)
        rows_index = np.arange(p1 - p0)[:, None]
        band_energy = energy[rows_index, last + 1] - energy[rows_index, first]
        band_sum = total[rows_index, last + 1] - total[rows_index, first]
        amplitude = np.sqrt(band_energy * to_amplitude)
        phase = np.angle(band_sum) + np.pi / 2 - order_numbers[None, :] * angle[starts + mid][:, None]
        phase = np.angle(np.exp(1j * phase))
        amplitude[last < first] = np.nan
        rows.append(np.column_stack([(starts + mid) / fs, mean_speed * 30 / np.pi, amplitude, phase]))
    return np.concatenate(rows)


def main():
    signal_path, out_path = sys.argv[1], sys.argv[2]
    fs, n_win, hop, orders, bandwidth = float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6]), float(sys.argv[7])
    data = np.fromfile(signal_path, dtype="<f8").reshape(-1, 2)
    x, speed = np.ascontiguousarray(data[:, 0]), np.ascontiguousarray(data[:, 1])
    del data
    loaded_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    start = time.perf_counter()
    tracks = order_tracks(x, speed, fs, n_win, hop, orders, bandwidth)
    seconds = time.perf_counter() - start
    tracks.astype("<f8").tofile(out_path)
    peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"seconds": seconds, "frames": len(tracks), "peak_rss_mb": peak_rss, "rss_after_load_mb": loaded_rss}))


if __name__ == "__main__":
    main()
