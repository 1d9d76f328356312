#!/usr/bin/env python3
"""The contact closed forms of `tests/it/contact_closed_forms.rs` in MuJoCo
(issue #27 item 0; `docs/contact-closed-forms.md` tabulates the result).

A free disc (the lab rig's bottom disc: 0.708 kg, I_p 1.9e-3 kg m^2, radius
76 mm; no rod, no gravity) on a flat wall, in MuJoCo's soft contact with the
contact law made a no-tension spring-dashpot of stiffness K_p: with a
constant impedance d (solimp d0 = d_width = d) and the direct reference
(solref = -k, -b) the normal acceleration of a single contact of a free body
is d (-k x - b x'), so k = K_p / (M d) and b = 2 zeta sqrt(K_p / M) / d,
zeta from the restitution e as drillsim's `zeta_for_restitution`. The
contact shape is a sphere of the disc's radius (the rim point of the
untilted disc, as in `benches/mujoco_rig.py`), the cone elliptic.

(a) The oblique impacts of the Rust test against Routh's rigid-body impact
with Coulomb friction; (b) the disc pressed on the wall by a constant force
from rest 1 mm away: its bounces and the time from which the contact is
sustained, against the no-tension spring-dashpot's closed form.

    ~/.cache/drillsim-mujoco-venv/bin/python benches/mujoco_contact.py

Prints one JSON object.
"""
import json
import math

import mujoco
import numpy as np

M = 0.708
I_P = 1.9e-3
R = 0.076
THICK = 0.01445
I_T = M * (3 * R * R + THICK * THICK) / 12.0
K_P = 2.7e5
M_T = 1.0 / (1.0 / M + R * R / I_P)
D_IMP = 0.99
WALL_X = 0.1


def restitution_for_zeta(z):
    w = math.sqrt(1.0 - z * z)
    rate = lambda t: math.exp(-z * t) * (math.cos(w * t) - z / w * math.sin(w * t))
    force = lambda t: math.exp(-z * t) * math.sin(w * t) / w + 2.0 * z * rate(t)
    a, b = 0.0, math.pi / w
    for _ in range(100):
        m = 0.5 * (a + b)
        if force(m) > 0.0:
            a = m
        else:
            b = m
    return -rate(0.5 * (a + b))


def zeta_for_restitution(e):
    a, b = 0.0, 0.99
    for _ in range(100):
        m = 0.5 * (a + b)
        if restitution_for_zeta(m) > e:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


def model(e, mu, dt):
    w = math.sqrt(K_P / M)
    k = K_P / (M * D_IMP)
    b = 2.0 * zeta_for_restitution(e) * w / D_IMP
    xml = f"""<mujoco>
  <option timestep="{dt}" gravity="0 0 0" cone="elliptic"/>
  <worldbody>
    <geom name="wall" type="plane" size="1 1 0.1" pos="{WALL_X} 0 0" zaxis="-1 0 0"
          friction="{mu} 0 0" solref="{-k} {-b}" solimp="{D_IMP} {D_IMP} 0.001 0.5 2" condim="3"/>
    <body name="disc" pos="0 0 0">
      <freejoint/>
      <inertial pos="0 0 0" mass="{M}" diaginertia="{I_T} {I_T} {I_P}"/>
      <geom type="sphere" size="{R}" friction="{mu} 0 0" solref="{-k} {-b}"
            solimp="{D_IMP} {D_IMP} 0.001 0.5 2" condim="3"/>
    </body>
  </worldbody>
</mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m)


def motion(d):
    v = d.qvel
    return {"v_n": v[0], "v_t": v[1], "spin": v[5]}


def normal_force(m, d):
    total = 0.0
    f = np.zeros(6)
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, f)
        total += f[0]
    return total


def routh(pre, e, mu):
    p_n = M * (1 + e) * pre["v_n"]
    s = pre["v_t"] + pre["spin"] * R
    p_t = -math.copysign(min(mu * p_n, M_T * abs(s)), s)
    return p_n, p_t, {"v_n": -e * pre["v_n"], "v_t": pre["v_t"] + p_t / M, "spin": pre["spin"] + p_t * R / I_P}


def impact(pre, e, mu, dt, gap0=1e-4):
    m, d = model(e, mu, dt)
    d.qpos[0] = WALL_X - R - gap0
    d.qvel[:] = [pre["v_n"], pre["v_t"], 0, 0, 0, pre["spin"]]
    mujoco.mj_forward(m, d)
    before, touched = motion(d), False
    for _ in range(int(0.2 / dt)):
        now = motion(d)
        mujoco.mj_step(m, d)
        f = normal_force(m, d)
        if not touched and f > 0:
            touched, before = True, now
        if touched and f <= 0 and d.qpos[0] < WALL_X - R:
            return before, motion(d)
    raise RuntimeError("no rebound")


def impact_errors(pre, post, e, mu):
    """As the Rust test's: P_n relative; P_t and the spin change relative to
    their sliding scales mu P_n and mu P_n R / I_p; the rebound angle in deg."""
    p_n, p_t, want = routh(pre, e, mu)
    angle = lambda x: math.degrees(math.atan(x["v_t"] / -x["v_n"]))
    scale = mu * p_n
    return [
        M * (pre["v_n"] - post["v_n"]) / p_n - 1,
        (M * (post["v_t"] - pre["v_t"]) - p_t) / scale,
        angle(post) - angle(want),
        ((post["spin"] - pre["spin"]) - (want["spin"] - pre["spin"])) / (scale * R / I_P),
    ]


CASES = [
    ("grazing slide, e 0.5, mu 0.1", {"v_n": 0.02, "v_t": 1.0, "spin": 0.0}, 0.5, 0.1),
    ("steep slide, e 0.9, mu 0.3", {"v_n": 0.1, "v_t": 0.2, "spin": 0.0}, 0.9, 0.3),
    ("back-spin slide, e 0.5, mu 0.3", {"v_n": 0.05, "v_t": 0.5, "spin": -10.0}, 0.5, 0.3),
    ("stick during impact, e 0.5, mu 0.9", {"v_n": 0.1, "v_t": 0.5, "spin": -4.0}, 0.5, 0.9),
    ("stick, rolling in, e 0.7, mu 0.3", {"v_n": 0.05, "v_t": 0.3, "spin": -0.3 / R}, 0.7, 0.3),
]


def pressed(f, e, mu, slip, dt, t_end, gap0=1e-3):
    """Exits from the wall and the last re-entry of a disc pushed by f."""
    m, d = model(e, mu, dt)
    d.qpos[0] = WALL_X - R - gap0
    d.qvel[5] = slip / R
    d.xfrc_applied[1, :3] = [f, 0, 0]
    mujoco.mj_forward(m, d)
    out, exits, impacts, late = True, [], [], []
    for k in range(int(t_end / dt)):
        mujoco.mj_step(m, d)
        now_out = d.qpos[0] < WALL_X - R
        if now_out and not out:
            exits.append(d.time)
        if out and not now_out:
            impacts.append(d.time)
        out = now_out
        if k * dt > 0.5 * t_end:
            late.append(normal_force(m, d))
    return exits, impacts, float(np.mean(late)), float(np.min(late))


def main():
    res = {"mujoco": mujoco.__version__, "impacts": [], "pressed": []}
    for name, pre, e, mu in CASES:
        for dt in [5e-5, 1e-4, 2e-4]:
            b, a = impact(pre, e, mu, dt)
            err = impact_errors(b, a, e, mu)
            res["impacts"].append({"case": name, "dt": dt, "P_n": err[0], "P_t": err[1], "angle_deg": err[2], "spin": err[3]})
    for f, e, slip in [(2.0, 0.5, 0.0), (2.0, 0.9, 0.0), (0.5, 0.7, 0.5)]:
        for dt in [5e-5, 1e-4, 2e-4]:
            exits, impacts, mean, mn = pressed(f, e, 0.3, slip, dt, 1.0)
            res["pressed"].append({"F": f, "e": e, "slip": slip, "dt": dt, "exits": exits, "last_impact": impacts[-1] if impacts else None, "late_N_mean": mean, "late_N_min": mn})
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
