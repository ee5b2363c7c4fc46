#!/usr/bin/env python3
"""Linear stability of the hybrid kinetic / yield model (MODEL.md sections 1-3).

Frozen-coefficient (short-wave) analysis: the equations

    d_t Phi + div(Phi u) = 0
    Phi (d_t u + u.grad u) = div(-p I + eta (grad u + grad u^T))
    Phi (d_t T + u.grad T) = 3/2 (2 eta D:D + div(lambda grad T)) - eps0 sqrt(T) (G Phi T + p_y)

are linearised about a uniform base state (Phi, U = (gamma y, 0), T) and a Fourier mode
exp(i k.x + s t) is inserted. Advection by the base flow is dropped (frozen coefficients: it only
rotates k on the time scale 1/gamma, slower than any growth that scales with |k|); the zero-order
term u'.grad U is kept. Gravity is left out (its stratification is a zero-order effect too). The
growth rate is max Re s over the eigenvalues and over directions of k. A model is well posed in
Hadamard's sense when max Re s stays bounded as |k| -> infinity (Barker et al., JFM 779, 2015).

Base states:
  (a) a resting bed, T = T_floor (the code's cap of the yield viscosity, flow.T_floor), u = 0;
  (b) a steadily sheared bed at low pressure: Phi just above Phi0, T = T_eq(gamma) = 3 eta0 gamma^2 / (2 eps0);
  (c) the same below Phi0 (no yield: only kinetic viscosity);
  (b0) as (b) with lambda0 = 0 (no conduction), to show what regularises the model.

    /usr/bin/python3 scripts/stability_analysis.py [out.png]

prints a table of max Re s against |k| and writes a plot (default stability_analysis.png).
"""
import sys

import numpy as np


class Model:
    def __init__(self, Phi0=0.56, T0=0.1, eta0=8e-4, eps0=371.0, lambda0=2e-3, Pm=0.632, T_floor=1e-20):
        self.Phi0, self.T0, self.eta0, self.eps0, self.lambda0, self.Pm, self.T_floor = Phi0, T0, eta0, eps0, lambda0, Pm, T_floor

    def G(self, Phi):
        return 1.0 / (1.0 - Phi / self.Pm)

    def py(self, Phi):
        return self.T0 * (Phi - self.Phi0) * self.G(Phi) if Phi > self.Phi0 else 0.0

    def p(self, Phi, T):
        return Phi * T * self.G(Phi) + self.py(Phi)

    def eta(self, Phi, T):
        return self.eta0 * (np.sqrt(T) * Phi * self.G(Phi) + self.py(Phi) / np.sqrt(max(T, self.T_floor)))

    def lam(self, Phi, T):
        return self.lambda0 * (np.sqrt(T) * Phi * self.G(Phi) + self.py(Phi) / np.sqrt(max(T, self.T_floor)))

    def sink(self, Phi, T):  # eps Phi T
        return self.eps0 * np.sqrt(T) * (self.G(Phi) * Phi * T + self.py(Phi))


def d(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


def growth(m, Phi, T, gamma, kvec):
    """Eigenvalues s of the linearised system for wavevector kvec; unknowns (Phi', ux', uy', T')."""
    kx, ky = kvec
    k2 = kx * kx + ky * ky
    hP, hT = 1e-7 * Phi, 1e-6 * T
    pP, pT = d(lambda x: m.p(x, T), Phi, hP), d(lambda x: m.p(Phi, x), T, hT)
    eta = m.eta(Phi, T)
    eP, eT = d(lambda x: m.eta(x, T), Phi, hP), d(lambda x: m.eta(Phi, x), T, hT)
    lam = m.lam(Phi, T)
    qP, qT = d(lambda x: m.sink(x, T), Phi, hP), d(lambda x: m.sink(Phi, x), T, hT)
    A = np.zeros((4, 4), complex)
    # mass: s Phi' = -Phi i k.u'
    A[0, 1], A[0, 2] = -1j * Phi * kx, -1j * Phi * ky
    # momentum: Phi s u' = -i k p' - eta (k^2 u' + k (k.u')) + i gamma eta' (ky, kx) - Phi gamma (uy', 0)
    for c, kc, ko in ((1, kx, ky), (2, ky, kx)):
        A[c, 0] = -1j * kc * pP + 1j * gamma * eP * ko
        A[c, 3] = -1j * kc * pT + 1j * gamma * eT * ko
        A[c, 1] += -eta * kc * kx
        A[c, 2] += -eta * kc * ky
        A[c, c] += -eta * k2
    A[1, 2] += -Phi * gamma
    # temperature: Phi s T' = 3/2 (eta' gamma^2 + 2 eta gamma i (kx uy' + ky ux') - lam k^2 T') - sink'
    A[3, 0] = 1.5 * eP * gamma**2 - qP
    A[3, 3] = 1.5 * eT * gamma**2 - 1.5 * lam * k2 - qT
    A[3, 1] = 1.5 * 2 * eta * gamma * 1j * ky
    A[3, 2] = 1.5 * 2 * eta * gamma * 1j * kx
    Minv = np.diag([1.0, 1 / Phi, 1 / Phi, 1 / Phi])
    return np.linalg.eigvals(Minv @ A)


def max_growth(m, Phi, T, gamma, k, ndir=90):
    best = -np.inf
    for th in np.linspace(0, np.pi, ndir, endpoint=False):
        s = growth(m, Phi, T, gamma, (k * np.cos(th), k * np.sin(th)))
        best = max(best, s.real.max())
    return best


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "stability_analysis.png"
    ks = np.logspace(0, 7, 29)
    sets = {
        "MODEL defaults": Model(),
        "softer bed": Model(Phi0=0.5, T0=0.3, Pm=0.64, T_floor=1e-6),
    }
    rows = []
    for name, m in sets.items():
        gamma = 10.0
        Teq = 1.5 * m.eta0 * gamma**2 / m.eps0
        cases = [
            ("(a) rest, T = T_floor", m, m.Phi0 + 0.05, m.T_floor, 0.0),
            ("(b) shear 10/s, Phi0+0.005", m, m.Phi0 + 0.005, Teq, gamma),
            ("(c) shear 10/s, Phi0-0.05", m, m.Phi0 - 0.05, Teq, gamma),
        ]
        m0 = Model(m.Phi0, m.T0, m.eta0, m.eps0, 0.0, m.Pm, m.T_floor)
        cases.append(("(b0) as (b), lambda0 = 0", m0, m.Phi0 + 0.005, Teq, gamma))
        for label, mm, Phi, T, g in cases:
            r = [max_growth(mm, Phi, T, g, k) for k in ks]
            rows.append((name, label, r))
    print("max Re s [1/s] against |k| [1/m]  (bounded as k grows = well posed)")
    hdr = "%-16s %-30s" % ("parameters", "base state") + "".join("%11.0e" % k for k in ks[::4])
    print(hdr)
    for name, label, r in rows:
        print("%-16s %-30s" % (name, label) + "".join("%11.3e" % v for v in r[::4]))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for name, label, r in rows:
            r = np.array(r)
            ax.loglog(ks, np.where(r > 0, r, np.nan), label=f"{name} {label} (>0)")
        ax.set_xlabel("|k| [1/m]")
        ax.set_ylabel("max Re s [1/s] (positive part)")
        ax.legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(out, dpi=120)
        print("plot:", out)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
