"""Figures for the physics stage (matplotlib imported lazily inside each function)."""
from __future__ import annotations

import numpy as np

__all__ = ["plot_ehl", "plot_study", "plot_mesh_ehl", "plot_stiffness", "plot_friction"]


def _axes(ax, nrows=1, ncols=1, figsize=(7, 4)):
    import matplotlib.pyplot as plt
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(nrows, ncols, figsize=figsize, squeeze=True)
    return fig, ax


def plot_ehl(res, ax=None, hertz=True):
    """Pressure P = p/p_H and film thickness h [um] against X = x/b (twin axes).
    ``res`` is an EHLResult or its Dataset."""
    ds = res.to_dataset() if hasattr(res, "to_dataset") else res
    fig, ax = _axes(ax)
    X = ds["X"].values
    ax.plot(X, ds["P"].values, "b-", label="P = p/p_H")
    if hertz:
        ax.plot(X, np.sqrt(np.clip(1 - X**2, 0, None)), "b:", lw=0.8, label="Hertz")
    ax.set_xlabel("X = x/b")
    ax.set_ylabel("P", color="b")
    ax2 = ax.twinx()
    ax2.plot(X, ds["h"].values * 1e6, "r-", label="h")
    ax2.set_ylabel("h [um]", color="r")
    hc = float(ds["h_c"]) * 1e6
    ax2.set_ylim(0, 3 * hc)
    ax.set_title(f"p_H = {float(ds['pH'])/1e9:.2f} GPa, h_c = {hc:.3f} um, h_min = {float(ds['h_min'])*1e6:.3f} um")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def plot_study(ds, axes=None):
    """Seed 000 parameter study: pressure (top) and film (bottom) profiles per value."""
    import matplotlib.pyplot as plt
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    else:
        fig = axes[0].figure
    X = ds["X"].values
    name = ds.attrs.get("parameter", "value")
    unit = ds["value"].attrs.get("units", "")
    for i, v in enumerate(ds["value"].values):
        axes[0].plot(X, ds["p"].values[i] / 1e9, label=f"{name} = {v:g} {unit}")
        axes[1].plot(X, ds["h"].values[i] * 1e6)
    axes[0].set_ylabel("p [GPa]")
    axes[1].set_ylabel("h [um]")
    axes[1].set_xlabel("X = x/b")
    hmax = float(np.nanmax(ds["h_c"].values)) * 1e6
    axes[1].set_ylim(0, 2.5 * hmax)
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"seed 000 study: {name}")
    return fig


def plot_mesh_ehl(ds, axes=None):
    """h_c, h_min and p_max along the line of action."""
    import matplotlib.pyplot as plt
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    else:
        fig = axes[0].figure
    s = ds["s"].values * 1e3
    axes[0].plot(s, ds["h_c"].values * 1e6, label="h_c")
    axes[0].plot(s, ds["h_min"].values * 1e6, label="h_min")
    axes[0].set_ylabel("film [um]")
    axes[0].legend(fontsize=8)
    axes[1].plot(s, ds["p_max"].values / 1e9, label="p_max")
    axes[1].plot(s, ds["pH"].values / 1e9, "--", label="p_H")
    axes[1].set_ylabel("pressure [GPa]")
    axes[1].set_xlabel("s from N1 [mm]")
    axes[1].legend(fontsize=8)
    for a in axes:
        for key in ("s_B_m", "s_D_m"):
            if key in ds.attrs:
                a.axvline(ds.attrs[key] * 1e3, color="k", lw=0.5, ls=":")
    return fig


def plot_stiffness(cs, ax=None):
    """Pair, dry mesh and combined stiffness over one mesh period with the Fourier fit."""
    fig, ax = _axes(ax)
    ph = cs["phase"].values
    if "k_j" in cs:
        for p in cs["pair"].values:
            ax.plot(ph, cs["k_j"].values[:, p] / 1e9, ":", lw=0.8, label=f"pair {p} (Ishikawa)")
        ax.plot(ph, cs["k_mesh"].values / 1e9, "k--", lw=1, label="dry mesh")
        ax.plot(ph, cs["k_z"].values / 1e9, "b-", label="combined k_z")
        ax.plot(ph, cs["k_fit"].values / 1e9, "r-", lw=0.8, label="Fourier fit")
    else:
        ax.plot(ph, cs["k_mesh"].values / 1e9, "k-", label="mesh")
    ax.set_xlabel("t / T_mesh")
    ax.set_ylabel("stiffness [GN/m]")
    ax.legend(fontsize=8)
    if "k_av_N_per_m" in cs.attrs:
        ax.set_title(f"k_av = {cs.attrs['k_av_N_per_m']/1e9:.3f} GN/m, "
                     f"k_ha/k_av = {cs.attrs['k_ha_over_k_av']:.3f}")
    return fig


def plot_friction(ds, ax=None):
    """Friction coefficient along the path of contact."""
    fig, ax = _axes(ax)
    ax.plot(ds["s"].values * 1e3, ds["mu"].values * ds["direction"].values)
    ax.set_xlabel("s from N1 [mm]")
    ax.set_ylabel("lambda * mu")
    return fig
