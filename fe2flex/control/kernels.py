"""The built-in controller of a [controller] table (controller.AttitudeController)
compiled with numba, one control sample at a time: the reference (fixed target
or eigenaxis slew, attitude.EigenaxisSlew), the quaternion feedback PD/PID
(attitude.QuaternionFeedback), the steering laws and their limits (steering.py)
and the command vector the loop holds (fe2flex.simulation.closed_loop).

The numpy classes are the reference: every formula here is theirs, in the same
order of operations where it matters (the quaternion products and rotations are
kinematics.py's own scalar functions, compiled), so a compiled closed loop
equals the Python driver's to round-off (tests/test_closed_loop_compiled.py).
What a class keeps between calls (the PID integral, the nominal wheel momentum
the first call fixes) lives in a small state array.

    cm = pack_controller(controller, N)      # ControllerModel (a named tuple)
    cs = controller_state(controller)        # (4,): integral (3), nominal h
    status = control_sample(t, y, noise_row, cm, cs, u, rec)

Steering law codes (STEER_*) and the record's columns (REC_*) are below; noise
is pre-drawn in Python (closed_loop.Sensor), one row per sample.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..dynamics.inputs import input_starts
from ..dynamics.kinematics import _hamilton, rotation_into
from ..dynamics.layout import OMEGA, QUATERNION, starts
from .attitude import trapezoid

#: steering laws (AttitudeController.steering_law)
STEER_TORQUE, STEER_RW, STEER_MP, STEER_SR, STEER_WBH, STEER_VSCMG = range(6)
STEERING_CODES = {"torque": STEER_TORQUE, "rw": STEER_RW, "moore-penrose": STEER_MP,
                  "singularity-robust": STEER_SR, "wie-bailey-heiberg": STEER_WBH, "vscmg": STEER_VSCMG}

#: what control_sample returns
OK, SINGULAR, NOT_FINITE = range(3)

#: columns of a record row (one per sample): commanded torque (3) N m, delivered
#: torque (3) N m, reference quaternion (4), pointing error rad, singularity
#: measure, saturation flags (3: gimbal rate, wheel torque, wheel speed)
REC_COMMANDED, REC_DELIVERED, REC_REFERENCE, REC_ERROR, REC_SINGULARITY, REC_SATURATED = 0, 3, 6, 10, 11, 12
REC_SIZE = 15

#: the state array: the PID integral of q_e,vec (3) s, the nominal momentum h (N m s; NaN: the first call sets it)
CS_INTEGRAL, CS_H = 0, 3
CS_SIZE = 4

#: period s; K, C, Ki (3,3) the feedback gains (Ki zero unless pid), J (3,3) the
#: law's inertia (feedforward: whether it has one), gyroscopic; target (4,);
#: slew: whether the reference is an eigenaxis slew, then its q0 (4,), axis (3,),
#: angle rad, t_acc, t_coast, t0 s and accel rad/s^2; steering (STEER_*); spins,
#: gimbals (int64) the wheels the law moves; s0, t0, g (K,3) the wheel axes at
#: gimbal angle 0; Iws, Ys, Yt, Yg (K,) kg m^2; rw_weights (spins,); lambda0, mu,
#: e0, dither_w (rad/s), null_motion (rad/s) of the CMG laws; ws0, wg, vmu of the
#: VSCMG law; the limits gimbal_rate rad/s, wheel_torque N m, wheel_speed rad/s
#: (inf: none); noise_attitude (whether the attitude is measured with noise);
#: N, K: modes and wheels of the state layout
ControllerModel = namedtuple("ControllerModel", (
    "period", "K_gain", "C_gain", "Ki", "pid", "J", "feedforward", "gyroscopic", "target",
    "slew", "slew_q0", "slew_axis", "slew_angle", "slew_t_acc", "slew_t_coast", "slew_t0", "slew_accel",
    "steering", "spins", "gimbals", "s0", "t0", "g", "Iws", "Ys", "Yt", "Yg", "rw_weights",
    "lambda0", "mu", "e0", "dither_w", "null_motion", "ws0", "wg", "vmu",
    "lim_gimbal_rate", "lim_wheel_torque", "lim_wheel_speed", "noise_attitude", "N", "K"))


def _f64(a) -> np.ndarray:
    return np.array(a, dtype=float, order="C")


def _limit(v) -> float:
    return np.inf if v is None else float(v)


def pack_controller(controller, n_modes: int, noise_attitude: bool = False) -> ControllerModel:
    """The ControllerModel of a controller.AttitudeController (its current
    parameters) for a state layout with ``n_modes`` modes; noise_attitude:
    whether the measured attitude carries noise (its table column is used)."""
    from .steering import CMGSteering, ReactionWheelSteering, VSCMGSteering
    law, st, w = controller.law, controller.steering, controller.model.wheels
    K = controller.model.n_wheels
    z3 = np.zeros((3, 3))
    slew = controller.slew
    code = STEERING_CODES[controller.steering_law]
    idx = lambda a: np.array(a, dtype=np.int64)  # noqa: E731
    spins, gimbals, rw_weights = idx([]), idx([]), np.zeros(0)
    lam, mu, e0, dw, nm, ws0, wg, vmu = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    lim = (None, None, None)
    if st is not None:
        spins, gimbals = idx(st.spins), idx(st.gimbals)
        lim = (st.limits.gimbal_rate, st.limits.wheel_torque, st.limits.wheel_speed)
        if isinstance(st, ReactionWheelSteering):
            rw_weights = np.ones(spins.size) if st.weights is None else _f64(st.weights)
        elif isinstance(st, CMGSteering):
            lam, mu, e0, dw, nm = st.lambda0, st.mu, st.e0, st.w, st.null_motion
        elif isinstance(st, VSCMGSteering):
            ws0, wg, vmu = st.ws0, st.wg, st.mu
    return ControllerModel(
        period=float(controller.period), K_gain=_f64(law.K), C_gain=_f64(law.C),
        Ki=_f64(law.Ki if law.Ki is not None else z3), pid=law.Ki is not None,
        J=_f64(law.inertia if law.inertia is not None else z3), feedforward=law.inertia is not None,
        gyroscopic=bool(law.gyroscopic), target=_f64(controller.config["target"]),
        slew=slew is not None, slew_q0=_f64(slew.q0 if slew else np.zeros(4)),
        slew_axis=_f64(slew.axis if slew else np.zeros(3)), slew_angle=float(slew.angle) if slew else 0.0,
        slew_t_acc=float(slew.t_acc) if slew else 0.0, slew_t_coast=float(slew.t_coast) if slew else 0.0,
        slew_t0=float(slew.t0) if slew else 0.0, slew_accel=float(slew.accel_limit) if slew else 0.0,
        steering=code, spins=spins, gimbals=gimbals, s0=_f64(w.spin_axis.reshape(K, 3)),
        t0=_f64(w.transverse_axis.reshape(K, 3)), g=_f64(w.gimbal_axis.reshape(K, 3)), Iws=_f64(w.Iws),
        Ys=_f64(w.Ys), Yt=_f64(w.Yt), Yg=_f64(w.Yg), rw_weights=_f64(rw_weights), lambda0=float(lam),
        mu=float(mu), e0=float(e0), dither_w=float(dw), null_motion=float(nm), ws0=float(ws0), wg=float(wg),
        vmu=float(vmu), lim_gimbal_rate=_limit(lim[0]), lim_wheel_torque=_limit(lim[1]),
        lim_wheel_speed=_limit(lim[2]), noise_attitude=bool(noise_attitude), N=int(n_modes), K=int(K))


def controller_state(controller) -> np.ndarray:
    """The state array (CS_*) of a controller.AttitudeController as it is now."""
    cs = np.full(CS_SIZE, np.nan)
    cs[CS_INTEGRAL:CS_INTEGRAL + 3] = controller.law.integral
    st = controller.steering
    if st is not None and st.h is not None:
        cs[CS_H] = st.h
    return cs


#: how every function here is compiled: cached; numpy's error model, so that a
#: division by zero gives inf or NaN as the numpy controller's does (a command
#: that is not finite is then NOT_FINITE, the Python driver's error) instead of
#: raising ZeroDivisionError from compiled code
_jit = njit(cache=True, error_model="numpy")

_hamilton_c = _jit(_hamilton)
_rotation_c = _jit(rotation_into)
_starts_c = _jit(starts)
_input_starts_c = _jit(input_starts)
_trapezoid_c = _jit(trapezoid)


@_jit
def _product(p, q, out):
    """out = p ⊗ q (kinematics.quaternion_product)."""
    out[0], out[1], out[2], out[3] = _hamilton_c(p[0], p[1], p[2], p[3], q[0], q[1], q[2], q[3])


@_jit
def _cross(a, b, out):
    """out = a x b (dynamics.terms.cross)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@_jit
def _matvec(M, x, out):
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += M[i, j] * x[j]
        out[i] = s


# -- the reference --------------------------------------------------------------
@_jit
def _reference(t, cm, qr, wr, wdr):
    """(q_r, omega_r, omegadot_r) at t (AttitudeController.reference)."""
    if not cm.slew:
        for i in range(4):
            qr[i] = cm.target[i]
        for i in range(3):
            wr[i] = 0.0
            wdr[i] = 0.0
        return
    th, thd, thdd = _trapezoid_c(t - cm.slew_t0, cm.slew_accel, cm.slew_t_acc, cm.slew_t_coast, cm.slew_angle)
    e = cm.slew_axis
    s = math.sin(th / 2)
    rot = np.empty(4)
    rot[0] = math.cos(th / 2)
    for i in range(3):
        rot[1 + i] = s * e[i]
        wr[i] = thd * e[i]
        wdr[i] = thdd * e[i]
    _product(cm.slew_q0, rot, qr)


# -- the attitude law -------------------------------------------------------------
@_jit
def _feedback(q, omega, qr, wr, wdr, h, cm, cs, tau):
    """tau (3,) N m of attitude.QuaternionFeedback.torque (module docstring of
    attitude.py), the PID integral advanced by one period in cs."""
    conj = np.empty(4)
    conj[0] = qr[0]
    for i in range(3):
        conj[1 + i] = -qr[i + 1]
    qe = np.empty(4)
    _product(conj, q, qe)
    n = math.sqrt(qe[0] * qe[0] + qe[1] * qe[1] + qe[2] * qe[2] + qe[3] * qe[3])
    sign = 1.0 if qe[0] / n >= 0 else -1.0
    for i in range(4):
        qe[i] = sign * (qe[i] / n)
    A = np.empty((3, 3))
    _rotation_c(qe, A)
    wrb = np.empty(3)                        # A^T omega_r: reference axes -> body axes
    wdb = np.empty(3)
    for i in range(3):
        wrb[i] = A[0, i] * wr[0] + A[1, i] * wr[1] + A[2, i] * wr[2]
        wdb[i] = A[0, i] * wdr[0] + A[1, i] * wdr[1] + A[2, i] * wdr[2]
    v = qe[1:]
    for i in range(3):
        s, c = 0.0, 0.0
        for j in range(3):
            s += -cm.K_gain[i, j] * v[j]
            c += cm.C_gain[i, j] * (omega[j] - wrb[j])
        tau[i] = s - c
    if cm.pid:
        for i in range(3):
            cs[CS_INTEGRAL + i] = cs[CS_INTEGRAL + i] + v[i] * cm.period
        x = np.empty(3)
        _matvec(cm.Ki, cs[CS_INTEGRAL:CS_INTEGRAL + 3], x)
        for i in range(3):
            tau[i] = tau[i] - x[i]
    if cm.feedforward:
        wx = np.empty(3)
        _cross(omega, wrb, wx)
        for i in range(3):
            wdb[i] = wdb[i] - wx[i]
        x = np.empty(3)
        _matvec(cm.J, wdb, x)
        for i in range(3):
            tau[i] = tau[i] + x[i]
        if cm.gyroscopic:
            _matvec(cm.J, omega, x)
            for i in range(3):
                x[i] = x[i] + h[i]
            _cross(omega, x, wx)
            for i in range(3):
                tau[i] = tau[i] + wx[i]


# -- steering ------------------------------------------------------------------------
@_jit
def _axes(s0, t0, gamma, s, t):
    """s_j, t_j (K,3) at the gimbal angles (WheelCluster.axes_at) from s0, t0 (K,3) at 0."""
    for j in range(s0.shape[0]):
        c, sn = math.cos(gamma[j]), math.sin(gamma[j])
        for a in range(3):
            s[j, a] = c * s0[j, a] + sn * t0[j, a]
            t[j, a] = -sn * s0[j, a] + c * t0[j, a]


@_jit
def _jacobians(Iws, Ys, Yt, Yg, gimbal_axis, s, t, Omega, w, D0, D, D1):
    """D0, D, D1 (3,K) of steering._jacobians (the wheels' inertias (K,) kg m^2 and gimbal axes (K,3))."""
    for j in range(Iws.shape[0]):
        sw = s[j, 0] * w[0] + s[j, 1] * w[1] + s[j, 2] * w[2]
        tw = t[j, 0] * w[0] + t[j, 1] * w[1] + t[j, 2] * w[2]
        dY = Ys[j] - Yt[j]
        hj = Iws[j] * Omega[j]
        g = gimbal_axis[j]
        wg = (w[1] * g[2] - w[2] * g[1], w[2] * g[0] - w[0] * g[2], w[0] * g[1] - w[1] * g[0])
        for a in range(3):
            D0[a, j] = Iws[j] * s[j, a]
            D1[a, j] = hj * t[j, a]
            D[a, j] = D1[a, j] + dY * (sw * t[j, a] + tw * s[j, a]) + Yg[j] * wg[a]


@_jit
def _singularity(D1, cols, h):
    """steering.singularity_measure of the columns ``cols`` of D1."""
    if cols.shape[0] == 0 or not h > 0:
        return 0.0
    M = np.zeros((3, 3))
    for a in range(3):
        for b in range(3):
            x = 0.0
            for j in cols:
                x += (D1[a, j] / h) * (D1[b, j] / h)
            M[a, b] = x
    return _det3_symmetric(M)


@_jit
def _det3_symmetric(M):
    """det M of a symmetric 3x3 M by its cofactors (steering.singularity_measure)."""
    a, b, c, d, e, f = M[0, 0], M[0, 1], M[0, 2], M[1, 1], M[1, 2], M[2, 2]
    return a * (d * f - e * e) - b * (b * f - c * e) + c * (b * e - c * d)


@_jit
def _solve3(M, b, x):
    """x = M^-1 b by the adjugate (steering._solve3); False when det M is 0 or not finite."""
    a, b_, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 0], M[1, 1], M[1, 2]
    g, h, i = M[2, 0], M[2, 1], M[2, 2]
    A, B, C = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * A + b_ * B + c * C
    if det == 0.0 or not math.isfinite(det):
        return False
    D, E, F = c * h - b_ * i, a * i - c * g, b_ * g - a * h
    G, H, I = b_ * f - c * e, c * d - a * f, a * e - b_ * d
    x0, y0, z0 = b[0], b[1], b[2]
    x[0] = (A * x0 + D * y0 + G * z0) / det
    x[1] = (B * x0 + E * y0 + H * z0) / det
    x[2] = (C * x0 + F * y0 + I * z0) / det
    return True


@_jit
def _minimum_norm(Q, W, tau, out):
    """out = -W Q^T (Q W Q^T)^-1 tau (steering.weighted_minimum_norm, negated); False: singular."""
    n = Q.shape[1]
    M = np.zeros((3, 3))
    for a in range(3):
        for b in range(3):
            x = 0.0
            for j in range(n):
                x += (Q[a, j] * W[j]) * Q[b, j]
            M[a, b] = x
    x = np.empty(3)
    if not _solve3(M, tau, x):
        return False
    for j in range(n):
        out[j] = -((Q[0, j] * W[j]) * x[0] + (Q[1, j] * W[j]) * x[1] + (Q[2, j] * W[j]) * x[2])
    return True


@_jit
def _cmg_rates(method, lambda0, mu, e0, dither_w, t, tau, A, h, gd_out):
    """gd = -A^# tau of CMGSteering.inverse for the method (STEER_MP, _SR or
    _WBH) with its lambda0, mu and dither (amplitude e0, frequency rad/s) at t s;
    False: singular."""
    hn = h if h != 0.0 else 1.0
    n = A.shape[1]
    An = np.empty((3, n))
    for a in range(3):
        for j in range(n):
            An[a, j] = A[a, j] / hn
    M = np.zeros((3, 3))
    for a in range(3):
        for b in range(3):
            x = 0.0
            for j in range(n):
                x += An[a, j] * An[b, j]
            M[a, b] = x
    if method != STEER_MP:
        lam = lambda0 * math.exp(-mu * _det3_symmetric(M))
        # lam E, E the dither matrix (steering.dither_matrix; the identity unless WBH)
        e1 = e2 = e3 = 0.0
        if method == STEER_WBH:
            e1 = e0 * math.sin(dither_w * t + 0.0)
            e2 = e0 * math.sin(dither_w * t + np.pi / 2)
            e3 = e0 * math.sin(dither_w * t + np.pi)
        for a in range(3):
            M[a, a] = M[a, a] + lam
        M[0, 1], M[1, 0] = M[0, 1] + lam * e3, M[1, 0] + lam * e3
        M[0, 2], M[2, 0] = M[0, 2] + lam * e2, M[2, 0] + lam * e2
        M[1, 2], M[2, 1] = M[1, 2] + lam * e1, M[2, 1] + lam * e1
    x = np.empty(3)
    if not _solve3(M, tau, x):
        return False
    for j in range(n):
        gd_out[j] = -((An[0, j] * x[0] + An[1, j] * x[1] + An[2, j] * x[2]) / hn)
    return True


@_jit
def _delta_gradient(s0, t0, Iws, gi, gamma, Omega, h):
    """steering.delta_gradient: d delta / d gamma_j for the gimbals gi (central
    differences, step 1e-6); s0, t0 (K,3) the axes at 0, Iws (K,) kg m^2."""
    K = s0.shape[0]
    out = np.zeros(gi.shape[0])
    s, t = np.empty((K, 3)), np.empty((K, 3))
    D1 = np.empty((3, K))
    g = np.empty(K)
    dd = np.empty(2)
    for k in range(gi.shape[0]):
        j = gi[k]
        for r in range(2):
            for i in range(K):
                g[i] = gamma[i]
            g[j] = gamma[j] + (1e-6 if r == 0 else -1e-6)
            _axes(s0, t0, g, s, t)
            for i in range(K):
                for a in range(3):
                    D1[a, i] = (Iws[i] * Omega[i]) * t[i, a]
            dd[r] = _singularity(D1, gi, h)
        out[k] = (dd[0] - dd[1]) / (2 * 1e-6)
    return out


@_jit
def _scaled(v, weight, limit):
    """v (K,) scaled as a whole (its direction kept) so that max_j |weight_j v_j|
    <= limit, in place; whether it had to be."""
    m = 0.0
    for j in range(v.shape[0]):
        m = max(m, abs(weight[j] * v[j]))
    if not m > limit:
        return False
    f = limit / m
    for j in range(v.shape[0]):
        v[j] = v[j] * f
    return True


@_jit
def _limited(gimbal_rate, wheel_torque, wheel_speed, Iws, Od, gd, Omega, sat):
    """SteeringLaw.limited in place for the limits gimbal_rate rad/s,
    wheel_torque N m, wheel_speed rad/s (inf: none): the rates scaled as a
    whole, the limits that acted flagged in sat (3,)."""
    K = Iws.shape[0]
    if K > 0 and gimbal_rate < np.inf and _scaled(gd, np.ones(K), gimbal_rate):
        sat[0] = 1.0
    # the spin motor torque is Iws (s . omegadot + Omegadot) ~ Iws Omegadot
    if K > 0 and wheel_torque < np.inf and _scaled(Od, Iws, wheel_torque):
        sat[1] = 1.0
    if K > 0 and wheel_speed < np.inf:
        # no acceleration that drives a wheel further past its speed limit
        for j in range(K):
            if abs(Omega[j]) >= wheel_speed and np.sign(Od[j]) == np.sign(Omega[j]) and Od[j] != 0:
                Od[j] = 0.0
                sat[2] = 1.0


@_jit
def _columns(D, cols, out, first):
    """out[:, first + k] = D[:, cols[k]] (loops: a slice copy costs numba more to compile)."""
    for k in range(cols.shape[0]):
        for a in range(3):
            out[a, first + k] = D[a, cols[k]]


@_jit
def _steer(cm, cs, t, tau, gamma, Omega, omega, s, tt, Od, gd, rec):
    """SteeringLaw.__call__: Od, gd (K,) for the torque tau; the delivered
    torque, the singularity measure and the saturations into rec; False: singular."""
    K, sj, gj = cm.K, cm.spins, cm.gimbals
    if math.isnan(cs[CS_H]):
        if gj.shape[0]:
            x = 0.0
            for j in gj:
                x += abs(cm.Iws[j] * Omega[j])
            cs[CS_H] = x / gj.shape[0]
        else:
            cs[CS_H] = 0.0
    h = cs[CS_H]
    D0, D, D1 = np.empty((3, K)), np.empty((3, K)), np.empty((3, K))
    _jacobians(cm.Iws, cm.Ys, cm.Yt, cm.Yg, cm.g, s, tt, Omega, omega, D0, D, D1)
    delta = _singularity(D1, gj, h)
    for j in range(K):
        Od[j] = 0.0
        gd[j] = 0.0
    ns, ng = sj.shape[0], gj.shape[0]
    if cm.steering == STEER_RW:
        Q = np.empty((3, ns))
        _columns(D0, sj, Q, 0)
        x = np.empty(ns)
        if not _minimum_norm(Q, cm.rw_weights, tau, x):
            return False
        for k in range(ns):
            Od[sj[k]] = x[k]
    elif cm.steering == STEER_VSCMG:
        Q = np.empty((3, ns + ng))
        W = np.empty(ns + ng)
        ws = cm.ws0 * math.exp(-cm.vmu * delta)
        _columns(D0, sj, Q, 0)
        _columns(D, gj, Q, ns)
        for k in range(ns):
            W[k] = ws
        for k in range(ng):
            W[ns + k] = cm.wg
        x = np.empty(ns + ng)
        if not _minimum_norm(Q, W, tau, x):
            return False
        for k in range(ns):
            Od[sj[k]] = x[k]
        for k in range(ng):
            gd[gj[k]] = x[ns + k]
    else:
        A = np.empty((3, ng))
        _columns(D, gj, A, 0)
        x = np.empty(ng)
        if not _cmg_rates(cm.steering, cm.lambda0, cm.mu, cm.e0, cm.dither_w, t, tau, A, h, x):
            return False
        if cm.null_motion > 0 and ng > 3:
            # + k (1 - A^+ A) grad delta (steering.null_projector; loops, not matmul: cheaper to compile)
            Ap = np.linalg.pinv(A)
            grad = _delta_gradient(cm.s0, cm.t0, cm.Iws, gj, gamma, Omega, h)
            Ag = np.zeros(3)
            for a in range(3):
                for k in range(ng):
                    Ag[a] += A[a, k] * grad[k]
            for i in range(ng):
                p = 0.0
                for a in range(3):
                    p += Ap[i, a] * Ag[a]
                x[i] = x[i] + cm.null_motion * (grad[i] - p)
        for k in range(ng):
            gd[gj[k]] = x[k]
    sat = rec[REC_SATURATED:REC_SATURATED + 3]
    _limited(cm.lim_gimbal_rate, cm.lim_wheel_torque, cm.lim_wheel_speed, cm.Iws, Od, gd, Omega, sat)
    for a in range(3):
        x = 0.0
        for j in range(K):
            x += D0[a, j] * Od[j]
        y = 0.0
        for j in range(K):
            y += D[a, j] * gd[j]
        rec[REC_DELIVERED + a] = -(x + y)
    rec[REC_SINGULARITY] = delta
    return True


# -- one sample ------------------------------------------------------------------------
@_jit
def control_sample(t, y, noise, cm, cs, u, rec):
    """The built-in controller at the sample time t s on the true state y:
    measure (closed_loop.Sensor: the noise row added), compute the command into
    u (nu,) (the compiled input layout) and the sample's record into rec
    (REC_SIZE,: the pointing error from the true state, as closed_loop._record).
    Returns OK, SINGULAR (a steering law's 3x3 system) or NOT_FINITE (a command)."""
    N, K = cm.N, cm.K
    _, o_g, o_gd, o_O, _, _ = _starts_c(N, K)
    g0, s0, _, t0, _, nu = _input_starts_c(K, N)
    # the measurement
    q, qt = np.empty(4), np.empty(4)           # measured, and true (for the record)
    nq = math.sqrt(y[QUATERNION] ** 2 + y[QUATERNION + 1] ** 2 + y[QUATERNION + 2] ** 2 + y[QUATERNION + 3] ** 2)
    for i in range(4):
        qt[i] = y[QUATERNION + i] / nq
        q[i] = qt[i]
    if cm.noise_attitude:
        dq = np.empty(4)
        vv = 0.0
        for i in range(3):
            dq[1 + i] = 0.5 * noise[i]
            vv += dq[1 + i] * dq[1 + i]
        dq[0] = math.sqrt(max(0.0, 1.0 - vv))
        _product(qt, dq, q)
    omega, gamma, gdot, Omega = np.empty(3), np.empty(K), np.empty(K), np.empty(K)
    for i in range(3):
        omega[i] = y[OMEGA + i] + noise[3 + i]
    for j in range(K):
        gamma[j] = y[o_g + j] + noise[6 + j]
        gdot[j] = y[o_gd + j] + noise[6 + K + j]
        Omega[j] = y[o_O + j] + noise[6 + 2 * K + j]
    # the reference and the law
    qr, wr, wdr = np.empty(4), np.empty(3), np.empty(3)
    _reference(t, cm, qr, wr, wdr)
    s, tt = np.empty((K, 3)), np.empty((K, 3))
    h = np.zeros(3)
    if K:
        _axes(cm.s0, cm.t0, gamma, s, tt)
        for a in range(3):
            x, z = 0.0, 0.0
            for j in range(K):
                x += (cm.Iws[j] * Omega[j]) * s[j, a]
                z += (cm.Yg[j] * gdot[j]) * cm.g[j, a]
            h[a] = x + z
    tau = np.empty(3)
    _feedback(q, omega, qr, wr, wdr, h, cm, cs, tau)
    for i in range(REC_SIZE):
        rec[i] = 0.0
    for i in range(nu):
        u[i] = 0.0
    for a in range(3):
        rec[REC_COMMANDED + a] = tau[a]
    for i in range(4):
        rec[REC_REFERENCE + i] = qr[i]
    if cm.steering == STEER_TORQUE:
        for a in range(3):
            u[t0 + a] = tau[a]
            rec[REC_DELIVERED + a] = tau[a]
        rec[REC_SINGULARITY] = np.nan
    else:
        Od, gd = np.empty(K), np.empty(K)
        if not _steer(cm, cs, t, tau, gamma, Omega, omega, s, tt, Od, gd, rec):
            return SINGULAR
        # a steered gimbal follows the commanded rate: the acceleration that gets
        # there at the end of the period (AttitudeController.__call__)
        for j in cm.gimbals:
            u[g0 + j] = (gd[j] - gdot[j]) / cm.period
        for j in cm.spins:
            u[s0 + j] = Od[j]
    for i in range(nu):
        if not math.isfinite(u[i]):
            return NOT_FINITE
    # the pointing error of the true attitude against the reference (closed_loop._record)
    conj = np.empty(4)
    conj[0] = qr[0]
    for i in range(3):
        conj[1 + i] = -qr[1 + i]
    d = np.empty(4)
    _product(conj, qt, d)
    rec[REC_ERROR] = 2.0 * math.atan2(math.sqrt(d[1] ** 2 + d[2] ** 2 + d[3] ** 2), abs(d[0]))
    return OK
