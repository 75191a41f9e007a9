"""Figures of a track: curvature, cant and irregularities against s (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path


def plot_track(track, output) -> Path:
    """Plot a :class:`~ridequal.track.Track` into ``output`` (format from the suffix), atomically.

    Four panels sharing s [m]: curvature [1/km], cant [mm], vertical and lateral irregularities per
    rail [mm].
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ridequal.errors import InputError
    from ridequal.io.atomic import atomic_path

    output = Path(output)
    fmt = output.suffix.lstrip(".").lower()
    if fmt not in ("png", "pdf", "svg"):
        raise InputError(f"unsupported figure format {output.suffix!r}; expected .png, .pdf or .svg",
                         file=output)
    s = track.s
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(11, 8.5), constrained_layout=True)
    ax[0].plot(s, track.curvature * 1e3, color="k", lw=1)
    ax[0].set_ylabel("curvature [1/km]\n(+ left)")
    ax[1].plot(s, track.cant * 1e3, color="tab:purple", lw=1)
    ax[1].set_ylabel("cant [mm]\n(+ right rail higher)")
    ax[2].plot(s, track.vert_left * 1e3, lw=0.6, label="left")
    ax[2].plot(s, track.vert_right * 1e3, lw=0.6, label="right")
    ax[2].set_ylabel("vertical [mm]\n(+ up)")
    ax[2].legend(loc="upper right", fontsize=8)
    ax[3].plot(s, track.lat_left * 1e3, lw=0.6, label="left")
    ax[3].plot(s, track.lat_right * 1e3, lw=0.6, label="right")
    ax[3].set_ylabel("lateral [mm]\n(+ left)")
    ax[3].legend(loc="upper right", fontsize=8)
    ax[3].set_xlabel("s [m]")
    for c in track.curves():
        for a in ax[:2]:
            a.axvspan(c.s_circ_start, c.s_circ_end, color="0.9", zorder=0)
    for a in ax:
        a.grid(True, lw=0.3)
    fig.suptitle(f"{track.name}: {track.length:g} m, step {track.step:g} m")
    try:
        with atomic_path(output) as tmp:
            fig.savefig(tmp, format=fmt, dpi=120)
    finally:
        plt.close(fig)
    return output
