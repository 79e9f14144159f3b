"""``render_mode="rgb_array"``: the leg, the exoskeleton cylinders and their chamber pressures."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from exo_env import env_kernel as EK
from exo_env.plant import kernel as K
from exo_env.plant.hydraulics import BAR, HydraulicParams
from exo_env.plant.leg import chain_points

if TYPE_CHECKING:
    from exo_env.env import KneeExoEnv


class Renderer:
    """Draws one frame per call with matplotlib's Agg backend (no display needed)."""

    def __init__(self, hydraulics: HydraulicParams, size_px: tuple[int, int] = (640, 400)) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.hydraulics = hydraulics
        dpi = 100
        self.fig = Figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax_leg = self.fig.add_axes((0.04, 0.08, 0.5, 0.84))
        self.ax_cyl = self.fig.add_axes((0.60, 0.62, 0.38, 0.30))
        self.ax_p = self.fig.add_axes((0.64, 0.10, 0.33, 0.40))

    def draw(self, env: KneeExoEnv, S: np.ndarray, row: np.ndarray, out: np.ndarray) -> np.ndarray:
        ax = self.ax_leg
        ax.clear()
        xk, yk = row[K.G_XK], row[K.G_YK]
        thigh_len = 0.45  # drawn length only
        hip = (xk + thigh_len * math.cos(row[K.G_PHI3]), yk + thigh_len * math.sin(row[K.G_PHI3]))
        for phi2, style, label in (
            (row[K.G_PHI2], dict(color="0.7", lw=4), "reference"),
            (S[K.S_PHI2], dict(color="tab:blue", lw=4), "simulated"),
        ):
            ax_, ay_, tx, ty = chain_points(xk, yk, row[K.G_PHI1], phi2, env.leg.to_array())
            ax.plot([hip[0], xk, ax_, tx], [hip[1], yk, ay_, ty], "-o", ms=4, label=label, **style)
        if env.grf in ("model", "data") and out[K.O_FY] > 1.0:  # ground force, at the foot
            ax_s, _, tx_s, _ = chain_points(xk, yk, row[K.G_PHI1], S[K.S_PHI2], env.leg.to_array())
            ground = self._ground(env)
            ax.arrow(
                float(0.5 * (ax_s + tx_s)),
                ground,
                float(out[K.O_FX]) / 3000.0,
                float(out[K.O_FY]) / 3000.0,
                width=0.006,
                color="tab:green",
            )
        ax.axhline(self._ground(env), color="k", lw=1)
        ax.set_xlim(xk - 0.7, xk + 0.5)
        ax.set_ylim(-0.1, yk + 0.55)
        ax.set_aspect("equal")
        ax.set_title(f"t = {S[K.S_T] - env._t0:5.2f} s   knee {math.degrees(out[K.O_PSI]):5.1f}°", fontsize=9)
        ax.legend(loc="upper left", fontsize=7)
        ax.set_xticks([])
        ax.set_yticks([])

        self._draw_cylinders(S, out)
        axp = self.ax_p
        axp.clear()
        p_bar = S[K.S_P : K.S_P + 4] / BAR
        top = self.hydraulics.rail_pressures_bar[-1]
        colors = ["tab:red" if c == self.hydraulics.n_rails - 1 else "tab:blue" for c in env._command]
        axp.bar(list("ABCD"), p_bar, color=colors)
        axp.set_ylim(0, top * 1.15)
        axp.set_ylabel("chamber pressure [bar]", fontsize=8)
        axp.set_title(f"force level {int(env._counters[EK.N_LEVEL])}", fontsize=9)
        axp.tick_params(labelsize=8)
        self.canvas.draw()
        buf = np.asarray(self.canvas.buffer_rgba())
        return buf[:, :, :3].copy()

    def _draw_cylinders(self, S: np.ndarray, out: np.ndarray) -> None:
        """The AB and CD cylinders with their pistons, chambers shaded by pressure."""
        import matplotlib
        from matplotlib.patches import Rectangle

        hp = self.hydraulics
        ax = self.ax_cyl
        ax.clear()
        top = hp.rail_pressures_bar[-1]
        shade = matplotlib.colormaps["coolwarm"]
        p = S[K.S_P : K.S_P + 4] / BAR
        s1 = min(max(out[K.O_Z1] / hp.stroke_ab_m, 0.0), 1.0)  # piston position along the stroke
        for row_y, (left, right), name in ((1.0, (0, 1), "AB"), (0.0, (2, 3), "CD")):
            length = 1.0 if name == "AB" else 0.5
            # A (and C) lie on the side toward which the piston moves as z grows
            ax.add_patch(Rectangle((0, row_y), s1 * length, 0.6, color=shade(p[left] / top)))
            ax.add_patch(Rectangle((s1 * length, row_y), (1 - s1) * length, 0.6, color=shade(p[right] / top)))
            ax.plot([s1 * length] * 2, [row_y - 0.05, row_y + 0.65], color="k", lw=3)
            ax.text(-0.03, row_y + 0.3, name, ha="right", va="center", fontsize=8)
            ax.text(0.02, row_y + 0.3, "ABCD"[left], fontsize=7, va="center")
            ax.text(length - 0.02, row_y + 0.3, "ABCD"[right], fontsize=7, va="center", ha="right")
        ax.set_xlim(-0.12, 1.02)
        ax.set_ylim(-0.1, 1.7)
        ax.axis("off")
        ax.set_title(f"cylinders: z1 = {out[K.O_Z1] * 1e3:.1f} mm, M_hyd = {out[K.O_MHYD]:+.0f} N·m", fontsize=8)

    @staticmethod
    def _ground(env: KneeExoEnv) -> float:
        return float(env.contact.ground_y_m) if env.contact is not None else 0.0

    def close(self) -> None:
        self.fig.clear()
