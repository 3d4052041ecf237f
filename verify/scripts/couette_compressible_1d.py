"""How far the compressible Couette start-up of the `walls` case is from the
incompressible series it is compared with.

Solves the 1D compressible Navier-Stokes equations across the channel (the
flow does not depend on x): cell-centred finite volumes, central fluxes,
classical RK4, no-slip adiabatic walls by ghost cells, the top wall moving at
U from t = 0. The same gas and flow as the case: rho = 1, U = 1, H = 1,
Re = U H / nu = 10 with constant mu, Pr = 0.72, gamma = 1.4, c = U / M.
Prints the L2 and max difference of u from the series at nu t / H^2 = 0.05.

Usage: python3 couette_compressible_1d.py MACH CELLS   (needs numpy)
Measured (2026-12-15): MACH 0.1, 1600 cells: L2 9.4e-5; 0.05, 400: 6.3e-6;
0.025, 400: 7.2e-7; 0.1 at 400 and 800 cells: 9.19e-5 and 9.35e-5.
"""
import numpy as np, math, sys
def run(M, N, T_visc=0.05, moving=True):
    g, Pr, mu = 1.4, 0.72, 0.1
    R = 1.0; cp = g * R / (g - 1); k = mu * cp / Pr
    dy = 1.0 / N; y = (np.arange(N) + 0.5) * dy
    p0 = 1.0 / (g * M * M)
    rho = np.ones(N); u = np.zeros(N); v = np.zeros(N); T = p0 / (rho * R) * np.ones(N)
    def cons(rho, u, v, T):
        e = R * T / (g - 1)
        return np.array([rho, rho * u, rho * v, rho * (e + 0.5 * (u * u + v * v))])
    def prim(Q):
        rho = Q[0]; u = Q[1] / rho; v = Q[2] / rho
        e = Q[3] / rho - 0.5 * (u * u + v * v); return rho, u, v, e * (g - 1) / R
    def rhs(Q):
        rho, u, v, T = prim(Q)
        # ghosts
        ex = lambda a, lo, hi: np.concatenate(([lo], a, [hi]))
        ug = ex(u, -u[0], 2 * 1.0 - u[-1]); vg = ex(v, -v[0], -v[-1])
        rg = ex(rho, rho[0], rho[-1]); Tg = ex(T, T[0], T[-1])
        # face values (N+1 faces)
        rf = 0.5 * (rg[1:] + rg[:-1]); uf = 0.5 * (ug[1:] + ug[:-1]); vf = 0.5 * (vg[1:] + vg[:-1])
        Tf = 0.5 * (Tg[1:] + Tg[:-1]); pf = rf * R * Tf
        vf[0] = 0; vf[-1] = 0; uf[0] = 0; uf[-1] = 1.0
        dudy = (ug[1:] - ug[:-1]) / dy; dvdy = (vg[1:] - vg[:-1]) / dy; dTdy = (Tg[1:] - Tg[:-1]) / dy
        dTdy[0] = 0; dTdy[-1] = 0
        txy = mu * dudy; tyy = 4.0 / 3.0 * mu * dvdy
        ef = R * Tf / (g - 1) + 0.5 * (uf * uf + vf * vf)
        F = np.array([rf * vf, rf * uf * vf - txy, rf * vf * vf + pf - tyy,
                      (rf * ef + pf) * vf - uf * txy - vf * tyy - k * dTdy])
        return -(F[:, 1:] - F[:, :-1]) / dy
    Q = cons(rho, u, v, T)
    t_end = T_visc / mu
    dt = min(0.3 * dy / (1 + 1 / M), 0.2 * dy * dy / (mu * max(4 / 3, g / Pr)))
    n = int(math.ceil(t_end / dt)); dt = t_end / n
    for _ in range(n):
        k1 = rhs(Q); k2 = rhs(Q + 0.5 * dt * k1); k3 = rhs(Q + 0.5 * dt * k2); k4 = rhs(Q + dt * k3)
        Q = Q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y, prim(Q)
def series(s, T=0.05):
    return s + sum(2 * (-1) ** n / (n * math.pi) * np.sin(n * math.pi * s) * math.exp(-n * n * math.pi ** 2 * T) for n in range(1, 200))
if __name__ == "__main__":
    M = float(sys.argv[1]); N = int(sys.argv[2])
    y, (rho, u, v, T) = run(M, N)
    d = u - series(y)
    print(f"M={M} N={N}: L2(u - incompressible) = {math.sqrt(np.mean(d*d)):.3e}, max {np.abs(d).max():.3e}, rho range {rho.min():.5f} {rho.max():.5f}, max|v| {np.abs(v).max():.2e}")
    np.savetxt(f"couette1d-M{M}-N{N}.txt", np.c_[y, u, rho, v, T], header="y u rho v T")
