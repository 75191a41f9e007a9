"""Make the bundled sample line track.csv from route.toml (this folder).

Usage (from the repository root)::

    .venv/bin/python sample_runs/sample_line/make_sample_line.py

The same data as ``ridequal track synth sample_runs/sample_line/route.toml -o track.csv`` (only the
header comments differ): the route's design geometry on its 0.5 m grid plus ERRI B176 low-level irregularities synthesised with the
route's seed and band. Deterministic: running it again gives a byte-identical file.
"""

from __future__ import annotations

from pathlib import Path

from ridequal.track import build_track, read_route, write_track

HERE = Path(__file__).resolve().parent


def comments(route) -> list[str]:
    irr = route.irregularities or {}
    return [
        f"ridequal sample line: {route.name}, {route.length:g} m, step {route.step:g} m, 2*b0 = "
        f"{route.contact_base:g} m",
        "made by sample_runs/sample_line/make_sample_line.py from route.toml",
        f"irregularities: {irr.get('psd')} seed {irr.get('seed')} band {irr.get('band')} m",
        "signs: curvature + left, cant + right rail higher, vert + up, lat + left",
    ]


def main() -> Path:
    route = read_route(HERE / "route.toml")
    track = build_track(route)
    return write_track(track, HERE / "track.csv", comments=comments(route))


if __name__ == "__main__":
    print(main())
