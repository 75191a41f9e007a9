"""Make en13848_sample.csv: a 200 m record at 0.25 m in the EN 13848 channel layout of a recording car.

Columns: s, radius (empty on straight), cant, level_left, level_right, alignment, gauge [mm], with a units
row and comments. Irregularities: ERRI B176 high level, seed 13, band 1-100 m; the alignment is written
with the opposite sign and the gauge channel 1.5 m late, as some recording cars deliver them, so a reader
needs flip=("alignment",), shift={"gauge": -1.5} to recover the per-rail values in per_rail.csv (the
same record, written with the ridequal per-rail columns).

Run: .venv/bin/python tests/data/track/make_en13848_sample.py
"""

from pathlib import Path

import numpy as np

from ridequal.track import Track, write_track
from ridequal.track.channels import shift_channel
from ridequal.track.synth import synthesize

HERE = Path(__file__).resolve().parent
STEP = 0.25
N = 801


def main():
    s = np.arange(N) * STEP
    d = synthesize(N, STEP, "erri_b176_high", seed=13, band=(1.0, 100.0))
    mm = {k: np.round(v * 1e3, 2) + 0.0 for k, v in d.items()}
    r = np.where(s >= 100, 800.0, 0.0)
    cant = np.where(s >= 100, 80.0, 0.0)
    gauge_late = shift_channel(mm["gauge"], 1.5, STEP)  # recorded 1.5 m late
    lines = ["# recording-car style EN 13848 channels (made by make_en13848_sample.py)",
             "# alignment sign reversed, gauge 1.5 m late",
             "s,radius,cant,level_left,level_right,alignment,gauge",
             "m,m,mm,mm,mm,mm,mm"]
    for i in range(N):
        lines.append(f"{s[i]:g},{'' if r[i] == 0 else f'{r[i]:g}'},{cant[i]:g},{mm['vert_left'][i]:.2f},"
                     f"{mm['vert_right'][i]:.2f},{-mm['alignment'][i]:.2f},{gauge_late[i]:.2f}")
    (HERE / "en13848_sample.csv").write_text("\n".join(lines) + "\n")
    # the truth in per-rail columns (alignment/gauge as synthesised, rounded like the channel file)
    ll = mm["alignment"] + mm["gauge"] / 2
    lr = mm["alignment"] - mm["gauge"] / 2
    t = Track.from_arrays(s, np.where(r > 0, 1 / 800.0, 0.0), cant * 1e-3, mm["vert_left"] * 1e-3,
                          mm["vert_right"] * 1e-3, ll * 1e-3, lr * 1e-3)
    write_track(t, HERE / "per_rail.csv", comments=["truth for en13848_sample.csv (make_en13848_sample.py)"])


if __name__ == "__main__":
    main()
