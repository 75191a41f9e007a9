"""Processing chain of running safety: each test names its source or derivation."""

import math

import numpy as np
import pytest

from ridequal.safety import (
    distance_grid,
    lowpass_zero_phase,
    nadal_limit,
    percentile,
    sliding_mean,
    sliding_mean_2m,
    sum_y_limit,
    sustained_over_distance,
    sustained_over_time,
    weinstock_limit,
)
from ridequal.safety.processing import (
    distance_from_speed,
    jnr_events,
    one_dimensional_estimate,
    quotient,
    sliding_rms,
    sustained_level,
)

DX = 0.0005  # sample spacing of the analytic test signals [m]


def _s(length=40.0):
    return np.arange(0.0, length + DX / 2, DX)


def test_pulse_1m_gives_0600():
    # derivation: a window of 2 m containing the whole 1 m pulse: (1.0·1 m + 0.2·1 m) / 2 m = 0.600
    s = _s()
    x = np.where((s >= 10.0) & (s <= 11.0), 1.0, 0.2)
    grid, m = sliding_mean_2m(s, x)
    assert m.max() == pytest.approx(0.600, abs=5e-4)
    assert np.diff(grid) == pytest.approx(0.5)  # output every 0.5 m


def test_pulse_1p8m_grid_origin_effect():
    # derivation (docs/safety.md "grid origin"): pulse on [10.0, 11.8] m.
    # origin 0: centre 11.0 -> window [10, 12] holds the whole pulse: (1.8 + 0.2·0.2)/2 = 0.920.
    # origin 0.2 m: best centre 10.7 -> window [9.7, 11.7] holds 1.7 m: (1.7 + 0.3·0.2)/2 = 0.880.
    s = _s()
    x = np.where((s >= 10.0) & (s <= 11.8), 1.0, 0.2)
    _, m0 = sliding_mean_2m(s, x)
    g2, m2 = sliding_mean_2m(s, x, origin=0.2)
    assert m0.max() == pytest.approx(0.920, abs=5e-4)
    assert m2.max() == pytest.approx(0.880, abs=5e-4)
    assert g2[0] % 0.5 == pytest.approx(0.2)


def test_grid_points_are_multiples_of_half_metre():
    g = distance_grid(3.1, 5.2)
    assert g.tolist() == [3.5, 4.0, 4.5, 5.0]
    assert distance_grid(3.1, 5.2, origin=0.2).tolist() == pytest.approx([3.2, 3.7, 4.2, 4.7, 5.2])


def test_mean_of_quotients_not_quotient_of_means():
    # safety.md §1: Y = 40 kN with Q alternating 40/80 kN: mean of Y/Q = (1 + 0.5)/2 = 0.750,
    # quotient of the means 40/60 = 0.667.
    s = _s(20.0)
    Q = np.where(np.floor(s / 0.25) % 2 == 0, 40e3, 80e3)
    Y = np.full_like(s, 40e3)
    grid = distance_grid(5.0, 15.0)
    mq = sliding_mean(s, quotient(Y, Q, 1.0), grid, 2.0)
    qm = sliding_mean(s, Y, grid, 2.0) / sliding_mean(s, Q, grid, 2.0)
    assert mq == pytest.approx(0.750, abs=2e-3)
    assert qm == pytest.approx(40 / 60, abs=2e-3)


@pytest.mark.parametrize("lam", [4.0, 10.0])
def test_sine_2m_mean_peak_is_sinc(lam):
    # derivation: (1/2)∫ sin(2π(c+u)/λ) du over [-1, 1] = sin(2πc/λ)·sinc(2/λ), numpy sinc(x) = sin(πx)/(πx);
    # the peak c = λ/4 is on the 0.5 m grid. λ = 4 m: 0.3 + 0.5·2/π = 0.6183.
    s = _s(4 * lam)
    x = 0.3 + 0.5 * np.sin(2 * np.pi * s / lam)
    _, m = sliding_mean_2m(s, x)
    assert m.max() == pytest.approx(0.3 + 0.5 * np.sinc(2.0 / lam), abs=1e-6)
    if lam == 4.0:
        assert m.max() == pytest.approx(0.6183, abs=5e-5)


@pytest.mark.parametrize("mu, expected", [(0.36, 1.200), (0.30, 1.342), (0.40, 1.118)])
def test_nadal_at_70_degrees(mu, expected):
    # safety.md §3: Nadal (tan γ − μ)/(1 + μ tan γ) at 70°
    assert nadal_limit(math.radians(70.0), mu) == pytest.approx(expected, abs=5e-4)


def test_weinstock_is_nadal_plus_mu():
    # Weinstock (1984): axle sum limit = Nadal + μ
    assert weinstock_limit(math.radians(70.0), 0.36) == pytest.approx(1.200 + 0.36, abs=5e-4)


def test_sum_y_limits():
    # safety.md §2: α·(10 + 2·Q0/3) kN: Q0 = 80 kN -> 63.33 kN; Q0 = 112.5 kN, α = 0.85 -> 72.25 kN
    assert sum_y_limit(80e3) == pytest.approx(63.333e3, abs=1.0)
    assert sum_y_limit(112.5e3, 0.85) == pytest.approx(72.25e3, abs=1e-6)


def test_percentile_rule_pinned():
    # docs/safety.md: numpy 'linear' (Hyndman-Fan type 7): h = (n-1)·q/100 = 999·0.9985 = 997.5015
    x = np.arange(1000.0)
    assert percentile(x, 99.85) == pytest.approx(997.5015, abs=1e-9)
    assert percentile(x, 0.15) == pytest.approx(1.4985, abs=1e-9)
    assert percentile(x[::-1], 50) == 499.5  # order does not matter


def test_distance_window_same_at_two_speeds_time_window_not():
    # A 1.2 m plateau of 0.9 on a 0.3 base, given as a function of distance, sampled at 1 kHz at 10 and
    # 40 m/s. Over distance (2 m mean; 5 ft sustained level) the results agree: 2 m mean peak
    # (0.9·1.2 + 0.3·0.8)/2 = 0.66, the 5 ft level 0.3 (the plateau is shorter than 1.524 m).
    # Over 50 ms the plateau lasts 0.12 s at 10 m/s (sustained: 0.9) but 0.03 s at 40 m/s (0.3).
    res = {}
    for v in (10.0, 40.0):
        fs = 1000.0
        t = np.arange(0.0, 60.0 / v, 1.0 / fs)
        s = v * t
        x = np.where((s >= 20.0) & (s <= 21.2), 0.9, 0.3)
        _, m2 = sliding_mean_2m(s, x)
        _, lev_d = sustained_over_distance(s, x, 1.524)
        _, lev_t = sustained_over_time(fs, x, 0.050)
        res[v] = (m2.max(), lev_d.max(), lev_t.max())
    assert res[10.0][0] == pytest.approx(0.66, abs=0.01)
    assert res[10.0][0] == pytest.approx(res[40.0][0], abs=0.01)
    assert res[10.0][1] == pytest.approx(0.3) and res[40.0][1] == pytest.approx(0.3)
    assert res[10.0][2] == pytest.approx(0.9) and res[40.0][2] == pytest.approx(0.3)


def test_sustained_level_is_min_over_every_window():
    # definition: level[i] = min(x[i : i+n]) (upper bound) / max (lower bound)
    x = np.array([0.0, 2.0, 3.0, 2.5, 0.0, 1.0])
    assert sustained_level(x, 3).tolist() == [0.0, 2.0, 0.0, 0.0]
    assert sustained_level(x, 3, upper=False).tolist() == [3.0, 3.0, 3.0, 2.5]


def test_lowpass_minus_3db_at_cutoff_and_zero_phase():
    # design rule (processing.lowpass_sos): the two-pass magnitude is 1/sqrt(2) at the cut-off;
    # zero phase: a symmetric pulse keeps its peak at the same sample.
    fs = 1000.0
    t = np.arange(0.0, 20.0, 1.0 / fs)
    y = lowpass_zero_phase(np.sin(2 * np.pi * 20.0 * t), fs, 20.0)
    amp = np.sqrt(2.0) * np.std(y[5000:15000])
    assert amp == pytest.approx(1 / np.sqrt(2), rel=0.01)
    pulse = np.exp(-0.5 * ((t - 10.0) / 0.02) ** 2)
    yp = lowpass_zero_phase(pulse, fs, 20.0)
    assert int(np.argmax(yp)) == int(np.argmax(pulse))
    low = lowpass_zero_phase(np.sin(2 * np.pi * 2.0 * t), fs, 20.0)
    assert np.max(np.abs(low - np.sin(2 * np.pi * 2.0 * t))[1000:-1000]) < 1e-3


def test_distance_from_speed_trapezoid():
    # exact for linear speed: v = 10 + 2t -> s = 10t + t²
    t = np.linspace(0, 5, 501)
    assert distance_from_speed(t, 10 + 2 * t) == pytest.approx(10 * t + t ** 2, abs=1e-9)


def test_sliding_rms_of_sine():
    # r.m.s. of a sine of amplitude A over whole periods = A/sqrt(2)
    s = np.arange(0, 400, 0.05)
    x = 3.0 * np.sin(2 * np.pi * s / 5.0)
    r = sliding_rms(s, x, np.array([200.0]), 100.0)
    assert r[0] == pytest.approx(3 / np.sqrt(2), rel=1e-4)


def test_jnr_short_event_limit():
    # JNR: Y/Q <= 0.8; an event of t < 0.05 s is allowed up to 0.04/t.
    fs = 1000.0
    yq = np.full(1000, 0.3)
    yq[100:130] = 1.2  # 0.03 s: limit 0.04/0.03 = 1.333 -> passes
    yq[300:330] = 1.5  # 0.03 s at 1.5 -> fails
    yq[500:560] = 0.85  # 0.06 s >= 0.05 s -> fails
    ev = jnr_events(fs, yq)
    assert [e["fails"] for e in ev] == [False, True, True]
    assert ev[0]["limit"] == pytest.approx(0.04 / 0.03)
    assert ev[2]["limit"] == 0.8


def test_one_dimensional_estimate():
    # mean + k·s with the sample standard deviation: values 1, 2, 3 -> 2 + 3·1 = 5
    assert one_dimensional_estimate([1.0, 2.0, 3.0], 3.0) == pytest.approx(5.0)


def test_bandpass_starts_in_steady_state_of_an_offset():
    # a record that starts inside a curve carries a quasi-static lateral acceleration (here 0.94 m/s²,
    # g·143 mm/1.5 m); a band-pass that starts from rest would ring through its 0.4 Hz high-pass and
    # fake a car-body r.m.s. — started in the steady state of the first sample, a constant gives 0
    from ridequal.safety.processing import bandpass_causal

    fs = 500.0
    x = np.full((2, 5000), 0.94)
    y = bandpass_causal(x, fs, 0.4, 10.0)
    assert np.max(np.abs(y)) < 1e-9
    # and a sine in the pass band still comes through at (close to) full amplitude after settling
    t = np.arange(20000) / fs
    s = 0.94 + 0.3 * np.sin(2 * np.pi * 2.0 * t)
    ys = bandpass_causal(s, fs, 0.4, 10.0)
    assert abs(np.max(np.abs(ys[-2500:])) - 0.3) < 0.03
