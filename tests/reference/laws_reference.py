#!/usr/bin/env python3
"""Independent reference implementation of the ignis coupling laws, written directly from
docs/equations.md (sections 2-5 and 7) with the documented decisions of docs/model.md:

  A2  hs^f = 1.4e6 J/kg
  A3  the regimes of (17) and (18) are selected by the solid temperature
  A6  Ds = Ks / (eosA * Cps), Ks = 0.754 W/(m K)  (Ds = 2.4e-7 m^2/s)
  A7  the sub-grid term of (16) is max(0, .)
  (15) beta is clamped below at 2

It runs `ignis laws --json` at states covering every regime of (17) and (18), both sides
of every breakpoint, and hot/cold gas for the reaction, and compares every key to 1e-9
relative. Standard library only.

Usage: python3 tests/reference/laws_reference.py [--bin PATH_TO_IGNIS] [--tol 1e-9]
Exit status 0 if every key agrees, 1 otherwise.

With --emit-json it runs no binary and prints the reference values instead: a JSON list of
{"state": {t_solid, t_gas, theta_g, slip, pressure}, "values": {key: value}}, one entry per
state. The test tests/tests/references/laws_reference.rs compares that with ignis-laws.
"""

import argparse
import json
import math
import os
import subprocess
import sys

# docs/equations.md section 7, SI.
Z = 5.5788e12
E = 149000.0
R0 = 8.31439
CPS = 1.717e3
CPG = 1.507e3
TF = 298.0
HSF = 1.4e6  # A2
HGF = 0.0
MUG = 2.406e-5
KG = 5.652e-2
DP = 1e-4
ES = 9.575e9
NU = 0.36
EOSA = 1829.984
EOSB = 0.160526e-6  # kg/(m^3 MPa) -> kg/(m^3 Pa)
BG = 2937.8e-6  # kg K/(m^3 MPa) -> per Pa
A_PORE = 50e-6
BETAE = 1.47e-4
T0 = 300.0
KS = 0.754  # A6


def rho_s(p, t):
    return (EOSA + EOSB * p) / (1.0 + BETAE * (t - T0))


def rho_g(p, t):
    return BG * p / t


def arrhenius(t):
    return Z * math.exp(-E / (R0 * t))


def kgs(t, th, rg, u):
    u = abs(u)
    if t <= 293.0:
        return 8.6276e8
    if t <= 453.0:
        return 8.6276e8 - 5.38163e6 * (t - 293.0)
    if th <= 0.8:
        return 288.26 * (1.0 - th) / th**2 * MUG / DP**2 + 1.75 * rg * u / (th * DP)
    re = th * rg * u * DP / MUG
    if re == 0.0:
        # lim cd*|u| = 24 mu / (th rho dp)
        cd_u = 24.0 * MUG / (th * rg * DP)
    elif re <= 1000.0:
        cd_u = 24.0 / re * (1.0 + 0.15 * re**0.687) * u
    else:
        cd_u = 0.44 * u
    return 0.75 * cd_u * rg / DP * th**-2.65


def nusselt(t, rg, u):
    if t <= 293.0:
        nu = 1e4
    elif t <= 453.0:
        nu = 9999.596 * (1.0 - math.exp(-0.038376 * (453.0 - t))) + 10.0
    elif t <= 473.0:
        nu = 10.0 - 0.4 * (t - 453.0)
    else:
        nu = 0.03 * rg * abs(u) * DP / MUG
    return max(nu, 2.0)


def drag_regime(t, th):
    if t <= 293.0:
        return "cold"
    if t <= 453.0:
        return "softening"
    return "ergun" if th <= 0.8 else "wen_yu"


def nusselt_regime(t):
    if t <= 293.0:
        return "cold"
    if t <= 453.0:
        return "decay"
    return "linear" if t <= 473.0 else "convective"


def reference(ts, tg, th, u, p):
    rs = rho_s(p, ts)
    rg = rho_g(p, tg)
    t_sel = ts  # A3
    nu = nusselt(t_sel, rg, u)
    ke = 6.0 * KG * nu / (DP**2 * th)
    ds = KS / (EOSA * CPS)
    ra_s = arrhenius(ts)
    ra_g = arrhenius(tg)
    alpha = (tg - ts) / ts
    beta = max(E * (tg - ts) / (R0 * ts**2), 2.0)
    phi = math.sqrt(2.0) / beta * (1.0 + (1.344 - 3.0 * alpha) / beta)
    uc = phi * math.sqrt(ds * ra_g)
    us = phi * math.sqrt(ds * ra_s)
    sub = max(0.0, 2.0 * th * (uc - us) / ((1.0 - th) * A_PORE))
    r = ra_s + sub
    bulk = ES / (3.0 * (1.0 - 2.0 * NU))
    shear = ES / (2.0 * (1.0 + NU))
    return {
        "regime_temperature": t_sel,
        "rho_s": rs,
        "rho_g": rg,
        "drho_s_dp": EOSB / (1.0 + BETAE * (ts - T0)),
        "drho_s_dt": -(EOSA + EOSB * p) * BETAE / (1.0 + BETAE * (ts - T0)) ** 2,
        "drho_g_dp": BG / tg,
        "drho_g_dt": -BG * p / tg**2,
        "bulk_modulus": bulk,
        "shear_modulus": shear,
        "elastic_wave_speed": math.sqrt((bulk + 4.0 * shear / 3.0) / rs),
        "h_s": HSF + CPS * (ts - TF),
        "h_g": HGF + CPG * (tg - TF),
        "re_p": th * rg * abs(u) * DP / MUG,
        "re_p_nusselt": rg * abs(u) * DP / MUG,
        "drag_regime": drag_regime(t_sel, th),
        "k_gs": kgs(t_sel, th, rg, u),
        "nusselt_regime": nusselt_regime(t_sel),
        "nusselt": nu,
        "k_e": ke,
        "heat_exchange_to_solid": ke * (1.0 - th) * th * (tg - ts),
        "arrhenius_rate": ra_s,
        "arrhenius_rate_gas": ra_g,
        "thermal_diffusivity": ds,
        "combustion_wave_speed": math.sqrt(ds * ra_g),
        "front_thickness": math.sqrt(ds * math.exp(E / (R0 * tg)) / Z),
        "phi": phi,
        "wave_speed_gas": uc,
        "wave_speed_solid": us,
        "subgrid_rate": sub,
        "reaction_rate": r,
        "mass_transfer_rate": (1.0 - th) * rs * r,
    }


P0 = 50.33e6
# (t_solid, t_gas, theta_g, slip, pressure): every regime and both sides of every breakpoint.
STATES = [
    (300.0, 300.0, 0.02, 0.0, P0),  # defaults: softening / decay
    (250.0, 250.0, 0.02, 0.0, P0),  # cold regimes
    (293.0, 293.0, 0.05, 1.0, P0),  # 293 K, cold side
    (293.001, 293.001, 0.05, 1.0, P0),  # 293 K, hot side
    (400.0, 1200.0, 0.02, 0.5, P0),  # hot gas over a softening solid
    (453.0, 453.0, 0.02, 0.0, P0),  # 453 K, cold side
    (453.001, 453.001, 0.02, 0.0, P0),  # 453 K, Ergun side (A4 jump)
    (463.0, 900.0, 0.3, 2.0, 1e7),  # Nusselt linear regime, Ergun with slip
    (473.0, 473.0, 0.5, 5.0, P0),  # 473 K, linear side
    (473.001, 473.001, 0.5, 5.0, P0),  # 473 K, convective side
    (600.0, 1500.0, 0.8, 3.0, P0),  # theta_g = 0.8: Ergun
    (600.0, 1500.0, 0.800001, 3.0, P0),  # theta_g > 0.8: Wen-Yu
    (700.0, 700.0, 0.9, 0.0, P0),  # Wen-Yu zero-slip limit
    (800.0, 1600.0, 0.9, 1.0, 2e6),  # Wen-Yu Re < 1000
    (800.0, 1600.0, 0.9, 2.89, P0),  # Wen-Yu Re = 999.1, just below 1000
    (800.0, 1600.0, 0.9, 2.90, P0),  # Wen-Yu Re = 1002.5, just above 1000
    (800.0, 1600.0, 0.9, 100.0, P0),  # Wen-Yu Re > 1000 (cd = 0.44)
    (1000.0, 1000.0, 0.95, -20.0, P0),  # negative slip, convective Nu
    (700.0, 400.0, 0.05, 0.0, P0),  # gas colder than solid: A7 clip
    (300.0, 305.0, 0.02, 0.0, P0),  # beta clamped at 2
    (2500.0, 2500.0, 0.99, 50.0, 1e5),  # hot, dilute, low pressure
]


def relative(a, b):
    if a == b:
        return 0.0
    return abs(a - b) / max(abs(a), abs(b))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_bin = os.path.join(here, "..", "..", "target", "debug", "ignis")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.environ.get("IGNIS_BIN", default_bin))
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--emit-json", action="store_true",
                    help="print the reference values as JSON instead of running ignis")
    args = ap.parse_args()

    if args.emit_json:
        names = ("t_solid", "t_gas", "theta_g", "slip", "pressure")
        out = [{"state": dict(zip(names, s)), "values": reference(*s)} for s in STATES]
        json.dump(out, sys.stdout, indent=1)
        print()
        return 0

    worst = (0.0, None, None)
    failures = 0
    for ts, tg, th, u, p in STATES:
        cmd = [args.bin, "laws", "--json", "--t-solid", repr(ts), "--t-gas", repr(tg),
               "--theta-g", repr(th), "--slip", repr(u), "--pressure", repr(p)]
        got = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        want = reference(ts, tg, th, u, p)
        for key, w in want.items():
            g = got[key]
            if isinstance(w, str):
                if g != w:
                    print(f"FAIL {key} at {(ts, tg, th, u, p)}: ignis {g!r}, reference {w!r}")
                    failures += 1
                continue
            if g is None or not math.isfinite(w):
                print(f"FAIL {key} at {(ts, tg, th, u, p)}: ignis {g}, reference {w}")
                failures += 1
                continue
            d = relative(g, w)
            if d > worst[0]:
                worst = (d, key, (ts, tg, th, u, p))
            if d > args.tol:
                print(f"FAIL {key} at {(ts, tg, th, u, p)}: ignis {g!r}, reference {w!r}, rel {d:.3e}")
                failures += 1
    n = len(STATES) * len(reference(*STATES[0]))
    print(f"compared {n} values at {len(STATES)} states; max relative difference "
          f"{worst[0]:.3e} ({worst[1]} at {worst[2]}); {failures} above {args.tol:g}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
