"""The compiled step of MedSwing-v0: plant integration over one control period (with heel
strikes, the impact map in multi-step mode, failures), reward, termination and observation in
one call, so that the Python side of a step only validates the action and builds ``info``."""

from __future__ import annotations

import math

from exo_env.med import cgb as K
from exo_env.plant.jit import hot_njit

# Episode scalars ``S`` (float64): configuration written by reset, results written by the step.
(
    S_Z_REF,
    S_T_SWING,
    S_DURATION,
    S_XP,
    S_TORQUE_PREV,
    S_HMAX,
    S_ANGLE_STD,
    S_RATE_STD,
    S_CMG,
    S_L,
    S_QZ,
    S_QU,
    S_DT,
    S_H,
    S_NSTEPS,
    S_TMAX,
    S_NSTRIKES,
    S_ZHS,
    S_THS,
    S_REWARD,
    S_REASON,
    S_HS,
    S_U,
) = range(23)
S_SIZE = 23

#: termination reasons (``S[S_REASON]``); 0 = running
REASONS = (None, "heel_strike", "leg_angle", "leg_rate", "non_finite_state", "no_heel_strike")
R_RUNNING, R_HEEL_STRIKE, R_ANGLE, R_RATE, R_NONFINITE, R_NO_HS = range(6)

BASE_NAMES = (
    "theta1",
    "theta2",
    "theta1_rate",
    "theta2_rate",
    "z",
    "z_ref",
    "t_swing",
    "swing_phase",
    "prosthetic_swing",
    "torque_prev",
)
CMG_NAMES = ("gimbal_angle", "momentum_remaining")


@hot_njit
def observe(x, gamma, S, normals, lo, hi, obs):
    """Write the observation into ``obs`` (float32): measured angles and rates (``x`` plus
    ``normals`` scaled by the noise levels), the output z of the measured angles, and the episode
    scalars, each clipped to [lo, hi] so that nothing outside the observation space (and
    nothing non-finite) is returned."""
    sa, sr = S[S_ANGLE_STD], S[S_RATE_STD]
    t1 = x[0] + sa * normals[0]
    t2 = x[1] + sa * normals[1]
    obs[0] = t1
    obs[1] = t2
    obs[2] = x[2] + sr * normals[2]
    obs[3] = x[3] + sr * normals[3]
    obs[4] = S[S_L] * (math.sin(t1) - math.sin(t2))
    obs[5] = S[S_Z_REF]
    obs[6] = S[S_T_SWING]
    obs[7] = S[S_T_SWING] / S[S_DURATION]
    obs[8] = S[S_XP]
    obs[9] = S[S_TORQUE_PREV]
    if S[S_CMG] > 0.5:
        obs[10] = gamma
        obs[11] = S[S_HMAX] * (1.0 - math.sin(gamma))
    for i in range(obs.shape[0]):
        v = obs[i]
        if not (v >= lo[i]):  # also catches NaN
            obs[i] = lo[i]
        elif v > hi[i]:
            obs[i] = hi[i]


@hot_njit
def env_step(command, x, P, A, out, S, normals, lo, hi, obs):
    """One control period with the (validated, clipped) command held; returns the termination
    reason (0 = running). Reward, mean torque and heel-strike results go to ``S``."""
    A[K.A_COMMAND] = command
    t_start = A[K.A_TIME]
    impulse0 = out[K.O_IMPULSE]
    dt = S[S_DT]
    remaining = dt
    qz = S[S_QZ]
    z_ref = S[S_Z_REF]
    reward = 0.0
    reason = R_RUNNING
    S[S_HS] = 0.0
    while True:
        t0 = A[K.A_TIME]
        status = K.advance(x, P, A, remaining, S[S_H], out)
        S[S_T_SWING] += A[K.A_TIME] - t0
        if status == K.RUNNING:
            break
        if status == K.HEEL_STRIKE:
            S[S_HS] = 1.0
            S[S_NSTRIKES] += 1.0
            z = S[S_L] * (math.sin(x[0]) - math.sin(x[1]))
            S[S_ZHS] = z
            S[S_THS] = A[K.A_TIME]
            reward -= qz * (z - z_ref) * (z - z_ref)
            if S[S_NSTRIKES] >= S[S_NSTEPS]:
                reason = R_HEEL_STRIKE
                break
            K.impact(x, P)
            w1 = A[K.A_W1]
            A[K.A_W1] = A[K.A_W2]  # the legs swap roles: the MED leg becomes the stance leg or the swing leg
            A[K.A_W2] = w1
            S[S_XP] = 1.0 - S[S_XP]
            S[S_T_SWING] = 0.0
            A[K.A_SNEG] = 0.0
            remaining = dt - (A[K.A_TIME] - t_start)
            if remaining <= 1e-12:
                break
            continue
        reason = R_ANGLE if status == K.FAIL_ANGLE else (R_RATE if status == K.FAIL_RATE else R_NONFINITE)
        reward -= qz * z_ref * z_ref  # charged as a landing at z = 0
        break
    elapsed = A[K.A_TIME] - t_start
    if S[S_CMG] > 0.5:
        u = (out[K.O_IMPULSE] - impulse0) / elapsed if elapsed > 0.0 else 0.0
    else:
        u = command
    reward -= S[S_QU] * u * u
    S[S_TORQUE_PREV] = u
    S[S_U] = u
    if reason == R_RUNNING and S[S_T_SWING] >= S[S_TMAX] - 1e-9:
        reason = R_NO_HS
        z = S[S_L] * (math.sin(x[0]) - math.sin(x[1]))
        reward -= qz * (z - z_ref) * (z - z_ref)
    S[S_REWARD] = reward
    S[S_REASON] = reason
    observe(x, A[K.A_GAMMA], S, normals, lo, hi, obs)
    return reason
