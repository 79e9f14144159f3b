"""``render_mode="rgb_array"`` for MedSwing-v0: the compass-gait biped, the target and the MED torque."""

from __future__ import annotations

import math

import numpy as np


class MedRenderer:
    """Draws one frame per call with matplotlib's Agg backend (no display needed)."""

    def __init__(self, size_px: tuple[int, int] = (480, 360)) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        dpi = 100
        self.fig = Figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.90))

    def draw(
        self,
        x: np.ndarray,
        leg_length_m: float,
        a_m: float,
        z_ref: float,
        torque_nm: float,
        torque_max_nm: float,
        t_s: float,
        med_is_swing: bool,
    ) -> np.ndarray:
        """The frame for CGB state ``x`` (stance foot at the origin; thesis angle convention)."""
        ax = self.ax
        ax.clear()
        L = leg_length_m
        t1, t2 = float(x[0]), float(x[1])
        hip = np.array([L * math.sin(t1), L * math.cos(t1)])
        foot = hip - L * np.array([math.sin(t2), math.cos(t2)])
        ax.axhline(0.0, color="0.4", lw=1)
        ax.plot([0.0, z_ref], [-0.03, -0.03], color="tab:green", lw=3, solid_capstyle="butt", label="z_ref")
        med, other = ("tab:red", "0.2") if med_is_swing else ("0.2", "tab:red")
        ax.plot([0.0, hip[0]], [0.0, hip[1]], color=other, lw=4)
        ax.plot([hip[0], foot[0]], [hip[1], foot[1]], color=med, lw=4)
        for p in (a_m / L * hip, hip + (L - a_m) / L * (foot - hip)):
            ax.plot(*p, "o", color="0.1", ms=7)
        ax.plot(*hip, "o", color="0.1", ms=12)
        # the MED torque as an arc on its leg, length proportional to |u|
        leg_mid = 0.5 * (hip + foot) if med_is_swing else 0.5 * hip
        frac = min(1.0, abs(torque_nm) / max(torque_max_nm, 1e-9))
        if frac > 0:
            ang = np.linspace(0.0, math.copysign(1.5 * math.pi * frac, torque_nm), 24)
            ax.plot(leg_mid[0] + 0.08 * np.cos(ang), leg_mid[1] + 0.08 * np.sin(ang), color="tab:orange", lw=2)
        ax.set_xlim(-0.9 * L, 1.4 * L)
        ax.set_ylim(-0.15 * L, 1.15 * L)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        z = L * (math.sin(t1) - math.sin(t2))
        ax.set_title(f"t = {t_s:.3f} s   z = {z:.3f} m (target {z_ref:.3f} m)   u = {torque_nm:.2f} N·m", fontsize=9)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()

    def close(self) -> None:
        self.fig.clear()
