"""RotorPy's Dryden turbulence against MIL-F-8785C, and ftsc's (docs/rotorpy.md).

RotorPy's ``rotorpy.wind.dryden_winds.DrydenGust`` wraps ``DrydenWind`` of
``rotorpy/wind/dryden_utils.py``, which imports torch at its top. Its numpy
classes do not use torch, so this script loads that file's source with the
``import torch`` line removed and runs RotorPy's own ``GustModelBase`` and
``DrydenWind`` code unchanged:

- the variance: RotorPy's filter is driven by ``np.random.uniform(-1, 1)``, one
  draw per call; the script drives ``GustModelBase.run`` with a unit impulse (the
  draw patched), so the output variance is exactly ``Σ h_k² / 3`` — compared with
  ``σ² dt / (3π)`` and with the standard's ``σ²`` — and checks it against the
  sample variance of a seeded run;
- the spectrum: the continuous filter behind RotorPy's Tustin recursion,
  ``H(s) = α (1 + b s) / (1 + c s)²`` with ``b = 2√3 L/V``, ``c = 2L/V``, ``α = σ
  sqrt(2L/(πV))``, read off its coefficients, with ``V = 2L/c``: every axis has
  the second-order (lateral) form with twice the length scale and ``V = 1 m/s``,
  where MIL-F-8785C's longitudinal ``u`` is first order and ``v``, ``w`` have
  ``L_v``, ``L_w`` and the airspeed (docs/wind.md);
- ftsc's turbulence through :class:`ftsc.integrations.rotorpy.FtscWind`: its
  sample standard deviations against the standard's ``σ``.

    python examples/rotorpy_dryden.py [docs/figures/rotorpy/dryden.png]
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import warnings
from pathlib import Path
from types import SimpleNamespace
from typing import Any
from unittest import mock

import numpy as np

FT = 0.3048  # m


def rotorpy_dryden() -> SimpleNamespace:
    """RotorPy's ``dryden_utils`` module (``GustModelBase``, ``DrydenWind``) loaded
    from its installed source without ``import torch`` (the numpy classes never use
    it; the batched ones, which do, are defined but not used)."""
    spec = importlib.util.find_spec("rotorpy.wind.dryden_utils")
    if spec is None or spec.origin is None:
        raise ImportError("rotorpy is not installed (pip install 'ftsc[rotorpy]')")
    source = Path(spec.origin).read_text(encoding="utf-8")
    lines = [ln for ln in source.splitlines() if ln.strip() != "import torch"]
    assert len(lines) == len(source.splitlines()) - 1, "dryden_utils.py changed: one 'import torch' line expected"
    namespace: dict[str, Any] = {"__name__": "rotorpy_dryden_utils_without_torch"}
    with warnings.catch_warnings():  # its plotting demo has an invalid escape sequence
        warnings.simplefilter("ignore", DeprecationWarning)
        exec(compile("\n".join(lines), spec.origin, "exec"), namespace)
    return SimpleNamespace(**namespace)


def impulse_response(gust: Any, dt: float, n: int) -> np.ndarray:
    """``h_k`` of RotorPy's recursion ``GustModelBase.run(dt)``: its uniform draw
    replaced by 1 at k = 0 and 0 after (the model's state is restored after)."""
    saved = (gust.u_km1, gust.u_km2, gust.y_km1, gust.y_km2)
    gust.u_km1 = gust.u_km2 = gust.y_km1 = gust.y_km2 = 0
    draws = iter([1.0] + [0.0] * (n - 1))
    with mock.patch.object(np.random, "uniform", lambda *a, **k: next(draws)):
        h = np.array([gust.run(dt) for _ in range(n)])
    gust.u_km1, gust.u_km2, gust.y_km1, gust.y_km2 = saved
    return h


def filter_of(gust: Any) -> dict[str, float]:
    """The continuous filter ``α (1 + b s)/(1 + c s)²`` behind a ``GustModelBase``
    (its ``alpha``, ``beta = α b``, ``delta = 2c``, ``gamma = c²``), and what it
    implies: the length scale ``L`` and airspeed ``V`` of ``b = 2√3 L/V``, ``c =
    2L/V``, ``α = σ sqrt(2L/(πV))``, and its ``σ``."""
    c = math.sqrt(gust.gamma)
    b = gust.beta / gust.alpha
    assert math.isclose(gust.delta, 2.0 * c, rel_tol=1e-12), "denominator is not (1 + c s)²"
    two_l_over_v = c
    assert math.isclose(b, math.sqrt(3.0) * two_l_over_v, rel_tol=1e-12), "numerator is not the lateral form"
    sigma = gust.alpha / math.sqrt(two_l_over_v / math.pi)
    return {"alpha": gust.alpha, "b": b, "c": c, "sigma": sigma}


def variance_check(
    sigma: float = 1.0, altitude: float = 2.0, dt: float = 0.01, seed: int = 0, sample_seconds: float | None = None
) -> dict[str, Any]:
    """RotorPy's DrydenWind at `altitude` with ``σ = sigma`` on every axis, sampled
    at `dt`: per axis, the exact output variance ``Σh²/3``, ``σ² dt/(3π)``, the
    sample variance of a seeded run (`sample_seconds` long; default 400 of the
    axis' time scales ``c``, at most 4000 s), the filter's time scale ``c = L'/V``
    and the standard's ``L`` of that axis at that altitude (``L_u = L_v``, ``L_w``)."""
    du = rotorpy_dryden()
    wind = du.DrydenWind(0.0, 0.0, 0.0, sigma, sigma, sigma, altitude)
    h_ft = altitude / FT
    l_w = altitude
    l_uv = h_ft / (0.177 + 0.000823 * h_ft) ** 1.2 * FT
    out: dict[str, Any] = {"sigma": sigma, "altitude": altitude, "dt": dt, "L_standard": (l_uv, l_uv, l_w)}
    axes = []
    state = np.random.get_state()
    try:
        axes_in = (("x", wind.wx_gust, l_uv), ("y", wind.wy_gust, l_uv), ("z", wind.wz_gust, l_w))
        for i, (name, gust, length) in enumerate(axes_in):
            f = filter_of(gust)
            n = int(25 * f["c"] / dt) + 1000  # h decays as t e^(−t/c): Σh² complete to ~1e-19
            h = impulse_response(gust, dt, n)
            exact = float(np.sum(h**2) / 3.0)
            np.random.seed(seed + i)
            # the sample run: long enough for ~1 % on the fastest axis (z); fewer samples on x, y
            m = int((sample_seconds or min(400.0 * f["c"], 4000.0)) / dt)
            y = np.array([gust.run(dt) for _ in range(m)])
            axes.append(
                {
                    "axis": name,
                    "exact_variance": exact,
                    "formula_variance": sigma**2 * dt / (3.0 * math.pi),
                    "sample_variance": float(np.var(y[min(int(10 * f["c"] / dt), m // 2) :])),
                    "standard_variance": sigma**2,
                    "c": f["c"],  # the filter's time scale L'/V (s)
                    "L_standard": length,  # MIL-F-8785C's L of that axis at this altitude (m)
                    "sigma_of_filter": f["sigma"],
                    "filter": f,
                }
            )
    finally:
        np.random.set_state(state)
    out["axes"] = axes
    return out


def ftsc_check(intensity: str = "light", altitude: float = 10 * FT, mean: float = 5.0, seconds: float = 2000.0):
    """Sample standard deviations of ftsc's turbulence through ``FtscWind`` (mean
    wind along x, so u = x, v = y, w = z) against the standard's σ."""
    from ftsc.integrations.rotorpy import FtscWind

    dt = 0.01
    wind = FtscWind({"mean": [mean, 0.0, 0.0], "turbulence": {"intensity": intensity, "altitude": altitude}}, dt=dt)
    w = np.array([wind.update(k * dt) for k in range(1, int(seconds / dt) + 1)]) - [mean, 0.0, 0.0]
    h_ft = altitude / FT
    w20 = {"light": 15.0, "moderate": 30.0, "severe": 45.0}[intensity] * 0.514444  # kt → m/s
    s_w = 0.1 * w20
    s_u = s_w / (0.177 + 0.000823 * h_ft) ** 0.4
    return {"sample_std": w.std(axis=0), "standard_std": np.array([s_u, s_u, s_w])}


def psd_rotorpy(omega: np.ndarray, f: dict[str, float]) -> np.ndarray:
    """``|H(iω)|²`` of RotorPy's continuous filter: the one-sided PSD (per rad/s) of
    its output for white noise of unit one-sided PSD, which integrates to ``σ²``.
    RotorPy's uniform draws (variance 1/3, one per step ``dt``) are white noise of
    one-sided PSD ``dt/(3π)``: its output's PSD is ``|H|² dt/(3π)``."""
    s = 1j * omega
    return np.abs(f["alpha"] * (1 + f["b"] * s) / (1 + f["c"] * s) ** 2) ** 2


def psd_standard(omega: np.ndarray, sigma: float, length: float, v: float, longitudinal: bool) -> np.ndarray:
    """MIL-F-8785C's one-sided PSD per rad/s (docs/wind.md), ``∫₀^∞ Φ dω = σ²``."""
    x = (length * omega / v) ** 2
    if longitudinal:
        return sigma**2 * (2 * length / (math.pi * v)) / (1 + x)
    return sigma**2 * (length / (math.pi * v)) * (1 + 3 * x) / (1 + x) ** 2


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("figure", nargs="?", help="write the spectra figure here (PNG)")
    parser.add_argument("--dt", type=float, default=0.01, help="RotorPy's step (s), default 0.01 (100 Hz)")
    args = parser.parse_args(argv)

    r = variance_check(dt=args.dt)
    print(f"RotorPy DrydenWind, σ = {r['sigma']} m/s on every axis, altitude {r['altitude']} m, dt = {r['dt']} s")
    print("axis  exact Σh²/3   σ²dt/(3π)    sample var  standard σ²   c = L'/V (s)  2 L_std/(1 m/s)")
    for a in r["axes"]:
        print(
            f"  {a['axis']}   {a['exact_variance']:.4e}  {a['formula_variance']:.4e}  {a['sample_variance']:.4e}"
            f"  {a['standard_variance']:.4e}   {a['c']:9.4f}     {2 * a['L_standard']:9.4f}"
        )
    print(
        f"  → RMS {math.sqrt(r['axes'][2]['exact_variance']):.4f} m/s for σ = 1 m/s at dt = {args.dt} s; "
        "every axis second order with L' = 2 L_std at V = 1 m/s"
    )
    f = ftsc_check()
    print("ftsc's Dryden (FtscWind, light, 10 ft, V = 5 m/s), sample σ over 2000 s vs the standard's:")
    print("  u, v, w:", np.round(f["sample_std"], 4), "vs", np.round(f["standard_std"], 4))

    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        omega = np.logspace(-3, 2, 400)
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), sharey=True)
        names = ("x (RotorPy) / u (standard)", "y / v", "z / w")
        for ax, a, ls, name, lon in zip(axes, r["axes"], r["L_standard"], names, (True, False, False)):
            scale = 3.0 * math.pi / r["dt"]  # RotorPy's output PSD is |H|² dt/(3π) (uniform draws of variance 1/3)
            ax.loglog(omega, psd_rotorpy(omega, a["filter"]) / scale, label="RotorPy's output (σ = 1, 100 Hz)")
            ax.loglog(omega, psd_rotorpy(omega, a["filter"]), "--", label="RotorPy's filter, unit noise")
            ax.loglog(omega, psd_standard(omega, 1.0, ls, 1.0, lon), ":", lw=2, label="MIL-F-8785C (σ = 1, V = 1)")
            ax.set_title(name)
            ax.set_xlabel("ω (rad/s)")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].set_ylabel("one-sided PSD ((m/s)² per rad/s)")
        axes[0].legend(fontsize=8)
        fig.suptitle(f"Dryden spectra at {r['altitude']} m: RotorPy's DrydenWind against the standard")
        fig.tight_layout()
        Path(args.figure).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=110)
        print("wrote", args.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
