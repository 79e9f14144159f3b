"""Ground-contact model: hand cases, an independent reference implementation, parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exo_env.params import ConfigError
from exo_env.plant.contact import (
    C_A1,
    C_A2,
    C_TOE_CY,
    CONTACT_ARRAY_FIELDS,
    TOUCHDOWN_LOOKBACK_S,
    ContactParams,
    contact_force,
    evaluate_contact,
    knee_moment,
    knee_moment_series,
    new_contact_memory,
)

BELT = 1.2  # m/s

# Constants with distinct, round values so hand calculations are easy to follow.
P = ContactParams(
    toe_threshold_y_m=0.03,
    ankle_threshold_y_m=0.10,
    toe_stiffness_x_n_m=1000.0,
    toe_stiffness_y_n_m=20000.0,
    ankle_stiffness_x_n_m=3000.0,
    ankle_stiffness_y_n_m=50000.0,
    toe_damping_x_ns_m=10.0,
    toe_damping_y_ns_m=200.0,
    ankle_damping_x_ns_m=30.0,
    ankle_damping_y_ns_m=500.0,
    blend_gain_1_m=10.0,
    blend_offset_m=0.1,
    ground_y_m=0.005,
)
C = P.to_array()
HIGH = 1.0  # m: far above both thresholds


def force(t, toe, toe_v, ankle, ankle_v, hip_x, memory, C=C, belt=BELT):
    return contact_force(t, *toe, *toe_v, *ankle, *ankle_v, hip_x, belt, memory, C)


def ankle_only(C=C):
    """Constants with the blend saturated at the ankle (alpha = 0 to double precision) while the
    ankle is ahead of x_H + a2: a1 = 1000 1/m. Used with the hip far behind (HIP_BEHIND)."""
    C = C.copy()
    C[C_A1] = 1000.0
    return C


HIP_BEHIND = -5.0  # m


# ---------------------------------------------------------------------------- hand cases
def test_no_contact_above_thresholds_gives_zero_force_and_resets_memory():
    mem = np.array([0.1, 0.2, 0.3, 0.4])  # a stale contact
    fx, fy, xc, yc = force(0.5, (0.1, HIGH), (0.0, -1.0), (0.0, HIGH), (0.0, -1.0), 0.0, mem)
    assert (fx, fy) == (0.0, 0.0)
    assert np.all(np.isnan(mem))
    assert yc == P.ground_y_m and math.isfinite(xc)


def test_first_contact_has_no_horizontal_spring_force_and_stores_the_anchor():
    mem = new_contact_memory()
    Ca = ankle_only()
    # ankle 2 cm below its threshold, at rest in the treadmill frame: no damping either
    fx, fy, _, _ = force(0.7, (0.2, HIGH), (0, 0), (0.3, 0.08), (0.0, 0.0), HIP_BEHIND, mem, Ca)
    assert fx == 0.0
    assert fy == pytest.approx(50000.0 * 0.02, rel=1e-12)
    assert mem[2:].tolist() == [0.7, 0.3] and np.isnan(mem[0]) and np.isnan(mem[1])
    # moving: only the damper acts on the first sample, on the treadmill-frame velocity
    mem = new_contact_memory()
    fx, _, _, _ = force(0.7, (0.2, HIGH), (0, 0), (0.3, 0.08), (-0.5, 0.0), HIP_BEHIND, mem, Ca)
    assert fx == pytest.approx(30.0 * 0.5, rel=1e-12)


def test_point_riding_on_the_belt_feels_no_horizontal_spring_force():
    mem = new_contact_memory()
    Ca = ankle_only()
    t = np.linspace(0.0, 0.4, 41)
    for tk in t:
        x = 0.3 - BELT * tk  # exactly with the belt
        fx, fy, _, _ = force(tk, (0.2, HIGH), (0, 0), (x, 0.09), (-BELT, 0.0), HIP_BEHIND, mem, Ca)
        # only the damper on the treadmill-frame velocity remains: -c_x v_x = +c_x v_belt
        assert fx == pytest.approx(30.0 * BELT, rel=1e-9)
        assert fy == pytest.approx(500.0)
    # without the damper the force vanishes
    Ca[CONTACT_ARRAY_FIELDS.index("ankle_damping_x_ns_m")] = 0.0
    mem = new_contact_memory()
    for tk in t:
        fx = force(tk, (0.2, HIGH), (0, 0), (0.3 - BELT * tk, 0.09), (-BELT, 0.0), HIP_BEHIND, mem, Ca)[0]
        assert abs(fx) < 1e-9


def test_point_standing_still_on_the_moving_belt_is_dragged_backward():
    mem = new_contact_memory()
    Ca = ankle_only()
    force(0.0, (0.2, HIGH), (0, 0), (0.3, 0.09), (0.0, 0.0), HIP_BEHIND, mem, Ca)
    fx, _, _, _ = force(0.1, (0.2, HIGH), (0, 0), (0.3, 0.09), (0.0, 0.0), HIP_BEHIND, mem, Ca)
    # anchor moved 0.12 m backward: spring -3000*0.12; at rest, no damping
    assert fx == pytest.approx(-3000.0 * BELT * 0.1, rel=1e-12)


def test_vertical_damping_only_while_moving_down():
    Ca = ankle_only()
    down = force(0.0, (0.2, HIGH), (0, 0), (0.3, 0.09), (-BELT, -0.2), HIP_BEHIND, new_contact_memory(), Ca)[1]
    up = force(0.0, (0.2, HIGH), (0, 0), (0.3, 0.09), (-BELT, +0.2), HIP_BEHIND, new_contact_memory(), Ca)[1]
    assert up == pytest.approx(50000.0 * 0.01, rel=1e-12)
    assert down == pytest.approx(50000.0 * 0.01 + 500.0 * 0.2, rel=1e-12)


def test_blend_limits_and_midpoint():
    toe, ankle = (0.25, 0.02), (0.10, 0.09)  # both in contact
    vel = (0.0, 0.0)
    f_toe = (0.0, 20000.0 * 0.01)
    f_ankle = (0.0, 50000.0 * 0.01)
    # ankle far ahead of the hip -> alpha = 0: ankle force, contact point at the ankle
    fx, fy, xc, _ = force(0.0, toe, vel, ankle, vel, hip_x=-5.0, memory=new_contact_memory())
    assert (fx, fy) == pytest.approx(f_ankle, abs=1e-9) and xc == pytest.approx(ankle[0])
    # ankle far behind the hip -> alpha = 1: toe force at the toe
    fx, fy, xc, _ = force(0.0, toe, vel, ankle, vel, hip_x=+5.0, memory=new_contact_memory())
    assert (fx, fy) == pytest.approx(f_toe, abs=1e-9) and xc == pytest.approx(toe[0])
    # x_H - x_G2 + a2 = 0 -> alpha = 1/2: the mean of both
    fx, fy, xc, _ = force(0.0, toe, vel, ankle, vel, hip_x=ankle[0] - 0.1, memory=new_contact_memory())
    assert fy == pytest.approx(0.5 * (f_toe[1] + f_ankle[1]))
    assert xc == pytest.approx(0.5 * (toe[0] + ankle[0]))
    # one blend step: alpha = 0.5 + 0.5 tanh(10 * 0.05)
    alpha = 0.5 + 0.5 * math.tanh(0.5)
    fy = force(0.0, toe, vel, ankle, vel, hip_x=ankle[0] - 0.05, memory=new_contact_memory())[1]
    assert fy == pytest.approx((1 - alpha) * f_ankle[1] + alpha * f_toe[1], rel=1e-12)


def test_vertical_force_is_clipped_at_zero():
    # a negative damping constant (rejected by ContactParams) would make the raw force negative
    Cbad = C.copy()
    Cbad[C_TOE_CY] = -1.0e5
    Cbad[C_A1], Cbad[C_A2] = 1000.0, 0.0
    fy = force(0.0, (0.1, 0.029), (-BELT, -1.0), (-0.2, HIGH), (0, 0), hip_x=0.0, memory=new_contact_memory(), C=Cbad)[
        1
    ]
    assert fy == 0.0


def test_new_contact_after_lift_off_sets_a_new_anchor():
    mem = new_contact_memory()
    Ca = ankle_only()
    force(0.0, (0.2, HIGH), (0, 0), (0.3, 0.09), (0, 0), HIP_BEHIND, mem, Ca)
    force(0.5, (0.2, HIGH), (0, 0), (0.0, 0.20), (0, 0), HIP_BEHIND, mem, Ca)  # lift-off
    assert np.all(np.isnan(mem))
    fx, _, _, _ = force(1.0, (0.2, HIGH), (0, 0), (0.35, 0.09), (0, 0), HIP_BEHIND, mem, Ca)
    assert fx == 0.0 and mem[2:].tolist() == [1.0, 0.35]


def test_knee_moment_cross_product():
    # a force whose line of action passes through the knee has no moment
    for angle in np.linspace(0.0, 2 * np.pi, 7):
        f = 700.0 * np.array([np.cos(angle), np.sin(angle)])
        c = np.array([0.12, 0.0])
        k = c + 0.37 * f / 700.0
        assert abs(knee_moment(f[0], f[1], c[0], c[1], k[0], k[1])) < 1e-9
    # vertical force 0.1 m ahead of the knee: +F*0.1 (counter-clockwise); horizontal force
    # 0.5 m below the knee pushing forward: +F*0.5
    assert knee_moment(0.0, 800.0, 0.1, 0.0, 0.0, 0.5) == pytest.approx(80.0)
    assert knee_moment(100.0, 0.0, 0.0, 0.0, 0.0, 0.5) == pytest.approx(50.0)
    series = knee_moment_series(
        np.array([[0.0, 800.0], [100.0, 0.0]]), np.zeros((2, 2)) + [0.1, 0.0], np.array([[0.0, 0.5], [0.1, 0.5]])
    )
    assert series == pytest.approx([80.0, 50.0])


# ----------------------------------------------------- trajectory vs independent reference
def reference_model(t, toe, toe_v, ankle, ankle_v, hip_x, belt, p: ContactParams):
    """Straight transcription of the model with a dictionary memory (independent of the kernel)."""
    points = {
        "toe": (
            toe,
            toe_v,
            p.toe_threshold_y_m,
            p.toe_stiffness_x_n_m,
            p.toe_stiffness_y_n_m,
            p.toe_damping_x_ns_m,
            p.toe_damping_y_ns_m,
        ),
        "ankle": (
            ankle,
            ankle_v,
            p.ankle_threshold_y_m,
            p.ankle_stiffness_x_n_m,
            p.ankle_stiffness_y_n_m,
            p.ankle_damping_x_ns_m,
            p.ankle_damping_y_ns_m,
        ),
    }
    first_contact: dict[str, tuple[float, float] | None] = {"toe": None, "ankle": None}
    out = np.zeros((t.size, 4))
    for k in range(t.size):
        f = {}
        for name, (pos, vel, thres, kx, ky, cx, cy) in points.items():
            x, y = pos[k]
            if y >= thres:
                first_contact[name] = None
                f[name] = np.zeros(2)
                continue
            if first_contact[name] is None:  # touchdown traced back along the velocity
                back = min((thres - y) / -vel[k, 1], TOUCHDOWN_LOOKBACK_S) if vel[k, 1] < 0 else 0.0
                first_contact[name] = (t[k] - back, x - vel[k, 0] * back)
            t0, x0 = first_contact[name]
            anchor = x0 - belt * (t[k] - t0)
            f[name] = np.array([kx * (anchor - x) - cx * vel[k, 0], ky * (thres - y) - cy * min(0.0, vel[k, 1])])
        alpha = 0.5 + 0.5 * np.tanh(p.blend_gain_1_m * (hip_x[k] - ankle[k, 0] + p.blend_offset_m))
        total = (1 - alpha) * f["ankle"] + alpha * f["toe"]
        out[k] = [total[0], max(total[1], 0.0), (1 - alpha) * ankle[k, 0] + alpha * toe[k, 0], p.ground_y_m]
    return out


def stepping_trajectory(n=500, period=1.0):
    """Two steps of a foot rolling heel -> toe while sliding against the belt."""
    t = np.arange(2 * n) * (period / n)
    s = (t / period) % 1.0
    w = 2 * np.pi * t / period
    ankle = np.column_stack([0.3 * np.cos(w), 0.12 + 0.05 * np.cos(w + 0.3)])
    toe = np.column_stack([ankle[:, 0] + 0.14, 0.05 + 0.04 * np.sin(w + 2.0)])
    ankle_v = np.column_stack([-0.3 * np.sin(w), -0.05 * np.sin(w + 0.3)]) * (2 * np.pi / period)
    toe_v = np.column_stack([ankle_v[:, 0], 0.04 * np.cos(w + 2.0) * 2 * np.pi / period])
    hip_x = 0.02 * np.sin(w) + 0 * s
    return t, toe, toe_v, ankle, ankle_v, hip_x


def test_trajectory_evaluation_matches_the_reference_transcription():
    t, toe, toe_v, ankle, ankle_v, hip_x = stepping_trajectory()
    p = P.replace(ankle_threshold_y_m=0.09, toe_threshold_y_m=0.03)
    knee = ankle + [0.0, 0.43]
    ev = evaluate_contact(t, toe, toe_v, ankle, ankle_v, hip_x, BELT, p, knee=knee)
    ref = reference_model(t, toe, toe_v, ankle, ankle_v, hip_x, BELT, p)
    # both points make and break contact in both steps
    assert (ankle[:, 1] < 0.09).mean() > 0.2 and (toe[:, 1] < 0.03).mean() > 0.2
    np.testing.assert_allclose(ev.force, ref[:, :2], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(ev.contact_point, ref[:, 2:], rtol=1e-12, atol=1e-12)
    m_ref = (ref[:, 2] - knee[:, 0]) * ref[:, 1] - (ref[:, 3] - knee[:, 1]) * ref[:, 0]
    np.testing.assert_allclose(ev.knee_moment, m_ref, rtol=1e-12, atol=1e-9)
    assert np.all(np.isfinite(ev.force)) and np.all(ev.force[:, 1] >= 0)


def test_trajectory_evaluation_continues_from_a_given_memory_without_modifying_it():
    t, toe, toe_v, ankle, ankle_v, hip_x = stepping_trajectory()
    half = t.size // 2 + 37
    whole = evaluate_contact(t, toe, toe_v, ankle, ankle_v, hip_x, BELT, P)
    first = evaluate_contact(t[:half], toe[:half], toe_v[:half], ankle[:half], ankle_v[:half], hip_x[:half], BELT, P)
    saved = first.memory.copy()
    second = evaluate_contact(
        t[half:], toe[half:], toe_v[half:], ankle[half:], ankle_v[half:], hip_x[half:], BELT, P, memory=first.memory
    )
    np.testing.assert_array_equal(first.memory, saved)
    np.testing.assert_allclose(np.vstack([first.force, second.force]), whole.force, rtol=0, atol=0)


def test_trajectory_evaluation_rejects_bad_input():
    t, toe, toe_v, ankle, ankle_v, hip_x = stepping_trajectory(n=60)
    bad = toe.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="'toe'"):
        evaluate_contact(t, bad, toe_v, ankle, ankle_v, hip_x, BELT, P)
    with pytest.raises(ValueError, match="'ankle_v'"):
        evaluate_contact(t, toe, toe_v, ankle, ankle_v[:-1], hip_x, BELT, P)
    with pytest.raises(ValueError, match="belt_speed"):
        evaluate_contact(t, toe, toe_v, ankle, ankle_v, hip_x, -1.0, P)
    with pytest.raises(ValueError, match="increasing"):
        evaluate_contact(t[::-1], toe, toe_v, ankle, ankle_v, hip_x, BELT, P)


# ------------------------------------------------------------------------------ parameters
def test_defaults_are_thesis_table_3_5_and_the_shipped_thesis_config():
    p = ContactParams()
    assert (p.toe_threshold_y_m, p.ankle_threshold_y_m) == (0.03, 0.099)
    assert (p.toe_stiffness_x_n_m, p.toe_stiffness_y_n_m) == (694.9, 13782.0)
    assert (p.ankle_stiffness_x_n_m, p.ankle_stiffness_y_n_m) == (8634.0, 64851.0)
    assert (p.toe_damping_x_ns_m, p.toe_damping_y_ns_m) == (1.021e-4, 997.1)
    assert (p.ankle_damping_x_ns_m, p.ankle_damping_y_ns_m) == (53.30, 1.044e-4)
    assert (p.blend_gain_1_m, p.blend_offset_m) == (10.0, 0.1)
    assert ContactParams.load("thesis_humod") == p


def test_to_array_follows_the_field_order():
    arr = P.to_array()
    assert arr.shape == (len(CONTACT_ARRAY_FIELDS),) and arr.dtype == np.float64
    for i, name in enumerate(CONTACT_ARRAY_FIELDS):
        assert arr[i] == getattr(P, name)
    assert C[C_A2] == P.blend_offset_m


def test_unknown_key_is_rejected_with_its_name(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("toe_threshold_y_m: 0.03\ntoe_stiffnes_y_n_m: 1.0\n")
    with pytest.raises(ConfigError, match="toe_stiffnes_y_n_m") as err:
        ContactParams.load(path)
    assert str(path) in str(err.value)


@pytest.mark.parametrize(
    "key, value",
    [
        ("ankle_stiffness_y_n_m", -1.0),
        ("toe_damping_y_ns_m", -0.1),
        ("blend_gain_1_m", 0.0),
        ("blend_offset_m", 3.0),
        ("ground_y_m", float("nan")),
        ("toe_threshold_y_m", "low"),
    ],
)
def test_out_of_range_values_are_rejected_with_the_key(tmp_path, key, value):
    with pytest.raises(ConfigError, match=key):
        ContactParams.from_mapping({key: value}, source="test")
    path = tmp_path / "c.yaml"
    path.write_text(f"{key}: {value}\n")
    with pytest.raises(ConfigError, match=key) as err:
        ContactParams.load(str(path))
    assert str(path) in str(err.value)


def test_missing_config_name_raises():
    with pytest.raises(ConfigError, match="no_such_contact"):
        ContactParams.load("no_such_contact")
