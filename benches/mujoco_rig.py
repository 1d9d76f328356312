#!/usr/bin/env python3
"""The drillsim lab rig in MuJoCo, for the side-by-side benchmark
(`benches/against-mujoco.sh`).

The rig is built from the same parameters as models/lab-rig-nominal.toml (read from
that file) and in the same segment layout as drillsim's chain: the top disc on
a hinge about z driven at constant speed, a half segment clamped under it, N-1
full segments and a half segment above the bottom disc, joined at the segment
mid-points by three hinges (x, y bending with EI/dl, z torsion with GJ/dl), the
bottom disc with its unbalanced mass. The shell is a ring of thin boxes whose
inner faces are tangent to the shell radius (MuJoCo has no hollow cylinder);
only the disc collides, with one contact per touching box. The contact
stiffness is K_p: MuJoCo's soft contact scales with the effective mass (as
Rapier's does), so its direct stiffness is calibrated once by a static press
to give K_p there.

Prints one JSON object: per (N, dt) the cost per step free and in sustained
contact (rotor pushed outward by 5 N and settled, as drillsim's bench), the real-time
factor, and at N = 8 the stick creep (slip speed under a tangential load of
0.9 mu N) and the rolling ratio (whirl over spin against -d/(D-d)).
"""
import json
import math
import sys
import time
import tomllib

import mujoco
import numpy as np

RING_BOXES = 256
# The boxes are as tall as the disc plus a margin (not the shell's 60 mm):
# MuJoCo's bounding-sphere prefilter then passes fewer of them.
BOX_HALF_HEIGHT = 0.012
# Only the boxes within this many of the disc's radial direction collide
# (updated every few steps from Python): a broad phase that knows the shell is
# a ring, as drillsim's hook does; with all 256 boxes live MuJoCo's narrow
# phase tests ~70 box-cylinder pairs per step near the wall.
WINDOW = 6
# The disc's collision shape: a sphere of the disc's radius has the disc's rim
# point for an untilted disc (the tilt's effect on the gap, h sin(psi), is
# ~1 % of the clearance here) and collides with a box in closed form; MuJoCo's
# cylinder-box test is its general convex one, ~0.25 ms a step in contact.
DISC_GEOM = "sphere"
# implicitfast treats joint stiffness explicitly: with the rod's hinge springs
# (per-segment torsion modes near 5.6e4 rad/s) it diverges within a
# millisecond at dt = 1e-4 and 2e-4. `discrete` (MuJoCo >= 3.13) solves in the
# metric M + hD + h^2 K, implicit in the springs as Rapier's multibody is.
INTEGRATOR = "discrete"
# Contact impedance and reference damping (direct form). MuJoCo lets a
# contact creep at a fraction (1 - d) of its unconstrained acceleration; at
# d = 0.9999 the static press no longer settles, so d is MuJoCo's usual 0.99.
D_IMP = 0.99
CONTACT_B = 50.0


def load_rig(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def mjcf(rig, n, dt, mu=0.3, contact_k=1.0, integrator=INTEGRATOR):
    """MJCF of the rig with n segments; contact_k is the direct contact stiffness."""
    rod, td, bd, im, sh = rig["rod"], rig["top_disc"], rig["bottom_disc"], rig["imbalance"], rig["shell"]
    L, d = rod["length"], rod["diameter"]
    dl = L / n
    r = 0.5 * d
    area = math.pi * r * r
    ei = rod["youngs_modulus"] * math.pi * d**4 / 64.0
    gj = rod["shear_modulus"] * math.pi * d**4 / 32.0
    mpl = rod["density"] * area

    def seg_inertial(length):
        m = mpl * length
        izz = 0.5 * m * r * r
        ixx = m * (3 * r * r + length * length) / 12.0
        return f'<inertial pos="0 0 {-0.5 * length}" mass="{m}" diaginertia="{ixx} {ixx} {izz}"/>'

    def hinges(j):
        kb, kt = ei / dl, gj / dl
        cb, ct = rod["bending_damping"], rod["torsion_damping"]
        return (
            f'<joint name="b{j}x" type="hinge" axis="1 0 0" stiffness="{kb}" damping="{cb}"/>'
            f'<joint name="b{j}y" type="hinge" axis="0 1 0" stiffness="{kb}" damping="{cb}"/>'
            f'<joint name="b{j}z" type="hinge" axis="0 0 1" stiffness="{kt}" damping="{ct}"/>'
        )

    rt = 0.5 * td["diameter"]
    ixx_t = 0.5 * td["inertia"] + td["mass"] * td["thickness"] ** 2 / 12.0
    rb = 0.5 * bd["diameter"]
    ixx_b = 0.5 * bd["inertia"] + bd["mass"] * bd["thickness"] ** 2 / 12.0
    body = (
        f'<body name="bottom" pos="0 0 {-0.5 * dl}">'
        f'<inertial pos="0 0 0" mass="{bd["mass"]}" diaginertia="{ixx_b} {ixx_b} {bd["inertia"]}"/>'
        f'<geom name="disc" type="{DISC_GEOM}" size="{rb} {0.5 * bd["thickness"]}" contype="1" conaffinity="2"/>'
        f'<body name="imbalance" pos="{im["radius"]} 0 {0.5 * bd["thickness"]}">'
        f'<inertial pos="0 0 0" mass="{max(im["mass"], 1e-9)}" diaginertia="1e-12 1e-12 1e-12"/></body>'
        "</body>"
    )
    for j in range(n, 0, -1):
        length = 0.5 * dl if j == n else dl
        z = -0.5 * dl if j == 1 else -dl
        body = f'<body name="rod{j}" pos="0 0 {z}">{hinges(j)}{seg_inertial(length)}{body}</body>'
    body = f'<body name="rod0" pos="0 0 0">{seg_inertial(0.5 * dl)}{body}</body>'
    top = (
        f'<body name="top" pos="0 0 0"><joint name="drive" type="hinge" axis="0 0 1"/>'
        f'<inertial pos="0 0 {0.5 * td["thickness"]}" mass="{td["mass"]}" diaginertia="{ixx_t} {ixx_t} {td["inertia"]}"/>'
        f"{body}</body>"
    )
    rs = 0.5 * sh["inner_diameter"]
    # Thick boxes (not the 5 mm wall): a deep contact cannot pass through them.
    wall = 0.05
    half_w = rs * math.tan(math.pi / RING_BOXES) * 1.02
    ring = []
    for i in range(RING_BOXES):
        a = 2 * math.pi * i / RING_BOXES
        c = rs + 0.5 * wall
        ring.append(
            f'<geom type="box" size="{0.5 * wall} {half_w} {BOX_HALF_HEIGHT}" '
            f'pos="{c * math.cos(a)} {c * math.sin(a)} {-L}" euler="0 0 {a}" contype="2" conaffinity="1"/>'
        )
    return f"""<mujoco model="lab-rig">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{dt}" integrator="{integrator}" gravity="0 0 -9.81" cone="elliptic"/>
  <default><geom friction="{mu} 0 0" solref="{-contact_k} {-CONTACT_B}" solimp="{D_IMP} {D_IMP} 0.001 0.5 2" condim="3"/></default>
  <worldbody>{top}{''.join(ring)}</worldbody>
  <actuator><velocity name="drive" joint="drive" kv="100"/></actuator>
</mujoco>"""


class Rig:
    def __init__(self, rig, n, dt, mu=0.3, contact_k=1.0):
        self.rig = rig
        self.model = mujoco.MjModel.from_xml_string(mjcf(rig, n, dt, mu, contact_k))
        self.data = mujoco.MjData(self.model)
        self.rotor = self.model.body("bottom").id
        self.dt = dt
        self.ring = np.array([g for g in range(self.model.ngeom) if self.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX])
        mujoco.mj_forward(self.model, self.data)
        self.focus()

    def focus(self):
        """Lets only the ring boxes near the disc's radial direction collide."""
        c = self.data.xpos[self.rotor]
        i0 = int(round(math.atan2(c[1], c[0]) / (2 * math.pi) * RING_BOXES))
        live = np.zeros(RING_BOXES, dtype=np.int32)
        live[np.arange(i0 - WINDOW, i0 + WINDOW + 1) % RING_BOXES] = 1
        self.model.geom_conaffinity[self.ring] = live
        self.model.geom_contype[self.ring] = 2 * live

    def step(self, n=1):
        self.focus()
        mujoco.mj_step(self.model, self.data, nstep=n)

    def displace(self, dx):
        """Bends the rod as under a tip load so that the disc moves by about dx along x."""
        m, d = self.model, self.data
        n = sum(1 for j in range(m.njnt) if m.joint(j).name.endswith("y"))
        L = self.rig["rod"]["length"]
        dl = L / n
        arms = [L - (0.5 * dl + (j - 1) * dl) for j in range(1, n + 1)]
        s2 = sum(a * a for a in arms)
        for j, arm in zip(range(1, n + 1), arms):
            d.qpos[m.joint(f"b{j}y").qposadr[0]] = -dx * arm / s2
        mujoco.mj_forward(m, d)

    def centre(self):
        return self.data.xpos[self.rotor].copy()

    def push(self, force):
        """A radial outward force at the disc centre (world)."""
        c = self.centre()
        rad = np.array([c[0], c[1], 0.0])
        nr = np.linalg.norm(rad)
        rad = rad / nr if nr > 0 else np.array([1.0, 0.0, 0.0])
        self.data.xfrc_applied[self.rotor, :3] = force * rad

    def contact_force(self):
        total = np.zeros(3)
        for i in range(self.data.ncon):
            f = np.zeros(6)
            mujoco.mj_contactForce(self.model, self.data, i, f)
            total += f[:3]
        return total


def clearance(rig):
    return 0.5 * (rig["shell"]["inner_diameter"] - rig["bottom_disc"]["diameter"])


def calibrate(rig, n, dt):
    """The direct contact stiffness that gives K_p in a static 10 N press."""
    k = 1e3
    for _ in range(4):
        sim = Rig(rig, n, dt, mu=0.0, contact_k=k)
        sim.model.dof_damping[:] = 2.0
        sim.displace(clearance(rig))
        sim.data.ctrl[0] = 0.0
        for _ in range(int(1.0 / dt)):
            sim.data.xfrc_applied[sim.rotor, :3] = [10.0, 0.0, 0.0]
            sim.step()
        pen = -min(sim.data.contact[i].dist for i in range(sim.data.ncon))
        fn = np.linalg.norm(sim.contact_force())
        k_now = fn / pen
        k *= rig["shell"]["contact_stiffness"] / k_now
    return k


# Untimed steps with the push before the timed ones, as drillsim's bench
# (CONTACT_SETTLING): released at the wall the rotor bounces before it rolls.
CONTACT_SETTLING = 1.0


def step_cost(rig, n, dt, contact, k, steps, reps=3, chunk=10):
    """Median wall time per step and the share of the timed chunks that end in contact."""
    runs = []
    for _ in range(reps):
        sim = Rig(rig, n, dt, mu=0.3, contact_k=k)
        sim.data.ctrl[0] = 73.8 * 2 * math.pi / 60.0
        if contact:
            sim.displace(clearance(rig))
            for _ in range(round(CONTACT_SETTLING / dt) // chunk):
                sim.push(5.0)
                sim.step(chunk)
        in_contact = 0
        t0 = time.perf_counter()
        for _ in range(steps // chunk):
            if contact:
                sim.push(5.0)
            sim.step(chunk)
            in_contact += sim.data.ncon > 0
        runs.append(((time.perf_counter() - t0) / (steps // chunk * chunk), in_contact / (steps // chunk)))
        if contact and sim.data.ncon == 0:
            print(f"warning: N={n} dt={dt}: no contact at the end", file=sys.stderr)
    runs.sort()
    return runs[len(runs) // 2]


def rolling_ratio(rig, n, dt, k):
    """Whirl over spin of the rotor pushed on the wall with 20 N (top at 3 rad/s, mu 1.5)."""
    sim = Rig(rig, n, dt, mu=1.5, contact_k=k)
    sim.model.opt.gravity[:] = 0.0
    sim.data.ctrl[0] = 3.0
    sim.displace(clearance(rig) - 1e-4)
    m, d = sim.model, sim.data

    def angles():
        c = sim.centre()
        q = d.xquat[sim.rotor]
        return math.atan2(c[1], c[0]), 2.0 * math.atan2(q[3], q[0])

    def unwrap(prev, x):
        return prev + (x - prev + math.pi) % (2 * math.pi) - math.pi

    w = a = None
    w0 = a0 = 0.0
    total, settle = int(1.5 / dt), int(0.5 / dt)
    for k_ in range(total):
        sim.push(20.0)
        sim.step()
        wi, ai = angles()
        w = wi if w is None else unwrap(w, wi)
        a = ai if a is None else unwrap(a, ai)
        if k_ == settle:
            w0, a0 = w, a
    want = -rig["bottom_disc"]["diameter"] / (rig["shell"]["inner_diameter"] - rig["bottom_disc"]["diameter"])
    return (w - w0) / (a - a0) / want - 1.0


def stick_creep(rig, n, dt, k):
    """Largest slip speed of the rim under a tangential 0.9 mu N (pressed with 10 N, top held),
    from 0.05 s after the load is applied to 0.5 s."""
    mu = 0.36
    sim = Rig(rig, n, dt, mu=mu, contact_k=k)
    sim.model.opt.gravity[:] = 0.0
    sim.model.dof_damping[1:] = 2.0
    sim.data.ctrl[0] = 0.0
    sim.displace(clearance(rig) - 1e-4)
    m, d = sim.model, sim.data
    for _ in range(int(1.0 / dt)):
        d.xfrc_applied[sim.rotor, :3] = [10.0, 0.0, 0.0]
        sim.step()
    creep = 0.0
    for step in range(int(0.5 / dt)):
        fn = abs(sim.contact_force()[0]) or 10.0
        c = sim.centre()
        rim = c + np.array([0.5 * rig["bottom_disc"]["diameter"], 0.0, 0.0])
        ft = np.array([0.0, 0.9 * mu * fn, 0.0])
        d.xfrc_applied[sim.rotor, :3] = [10.0, ft[1], 0.0]
        # Applied at the rim point: the moment about the centre of mass.
        com = d.xipos[sim.rotor]
        d.xfrc_applied[sim.rotor, 3:] = np.cross(rim - com, ft)
        sim.step()
        v = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, sim.rotor, v, 0)
        # Velocity of the rim point: v_com + w x (rim - com).
        w, vc = v[:3], v[3:]
        rim = sim.centre() + np.array([0.5 * rig["bottom_disc"]["diameter"], 0.0, 0.0])
        vr = vc + np.cross(w, rim - d.xipos[sim.rotor])
        if step * dt >= 0.05:  # after the load's onset
            creep = max(creep, abs(vr[1]))
    return creep


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "models/lab-rig-nominal.toml"
    sizes = [int(x) for x in (sys.argv[2].split(",") if len(sys.argv) > 2 else ["8", "16", "32"])]
    dts = [float(x) for x in (sys.argv[3].split(",") if len(sys.argv) > 3 else ["2e-4", "1e-4"])]
    rig = load_rig(path)
    out = {"mujoco": mujoco.__version__, "integrator": INTEGRATOR, "ring_boxes": RING_BOXES, "runs": []}
    for n in sizes:
        for dt in dts:
            k = calibrate(rig, n, dt)
            steps = 2000 if n < 32 else 1000
            row = {"segments": n, "dt": dt, "contact_k": k}
            for contact in (False, True):
                per, share = step_cost(rig, n, dt, contact, k, steps)
                key = "contact" if contact else "free"
                row[f"{key}_per_step"] = per
                row[f"{key}_contact_share"] = share
                row[f"{key}_real_time_factor"] = dt / per
            if n == 8:
                row["stick_creep"] = stick_creep(rig, n, dt, k)
                row["rolling_ratio_error"] = rolling_ratio(rig, n, dt, k)
            out["runs"].append(row)
            print(json.dumps(row), file=sys.stderr)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
