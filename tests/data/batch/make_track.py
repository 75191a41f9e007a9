"""Make ``curve_r500.csv``: 60 m straight, 40 m clothoid, 200 m of R = 500 m (left) with 100 mm cant.

No irregularities. Used by the batch tests for the cant-deficiency to speed conversion. Run from this
folder: ``python make_track.py``.
"""

from pathlib import Path

from ridequal.track import ideal_track, write_track

track = ideal_track(300.0, step=0.5, radius=500.0, cant=0.100, transition=40.0, lead_in=60.0)
write_track(track, Path(__file__).with_name("curve_r500.csv"),
            comments=["made by tests/data/batch/make_track.py: ideal track, R = 500 m, cant 100 mm"])
