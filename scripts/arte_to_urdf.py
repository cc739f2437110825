#!/usr/bin/env python3
"""Build models/fanuc_m710ic70.urdf from two public tables, and check every model's inertials.

    python3 scripts/arte_to_urdf.py                 # write models/fanuc_m710ic70.urdf + report
    python3 scripts/arte_to_urdf.py --check-only    # only verify; write nothing
    python3 scripts/arte_to_urdf.py --check-models models   # PD / triangle check of all URDFs

Sources (numbers only, see models/README.md):
  * geometry, position and velocity limits: ROS-Industrial fanuc_m710ic_support (m710ic50
    macro; the /70 has the same arm). All link frames are parallel to the base at q = 0.
  * efforts: the study's torque bounds, eq. (23).
  * inertials: the ARTE toolbox M-710iC/50 table, given in ARTE's standard-DH link frames,
    COM in the link's DH frame, inertia tensor about the DH frame ORIGIN.
  * joint friction: ABB IRB 2400 identification scaled to this arm class (estimate).

What the script does:
  1. finds the joint mapping q_arte = s * q_urdf + o (element-wise) under which every DH frame
     i is rigidly attached to URDF link i, i.e. X_i = T_urdf_i(q)^-1 T_dh_i(s*q+o) is
     constant in q (rotation and translation);
  2. moves each ARTE inertia tensor from the DH origin to the COM (parallel-axis theorem) and
     rotates COM and tensor into the URDF link frame with X_i;
  3. re-derives M(q) and G(q) both ways (raw DH table vs. converted URDF numbers) at random q;
  4. writes the URDF with repr() floats so that it reproduces the conversion to ~1e-15.

Only numpy is needed. Units: m, kg, kg m^2, rad, s, N m.
"""

import argparse
import itertools
import math
import pathlib
import sys
import xml.etree.ElementTree as ET

import numpy as np

PI = math.pi
GRAVITY = np.array([0.0, 0.0, -9.81])  # m/s^2, world z up

# ---------------------------------------------------------------------------------------------
# ARTE, robots/FANUC/M_710iC_50/parameters.m: standard DH (T = Rz(theta) Tz(d) Tx(a) Rx(alpha)).
DH_D = [0.565, 0.0, 0.0, 1.016, 0.0, 0.175]
DH_A = [0.15, 0.87, 0.17, 0.0, 0.0, 0.0]
DH_ALPHA = [PI / 2, 0.0, PI / 2, PI / 2, -PI / 2, 0.0]
DH_THETA0 = [PI / 2, PI / 2, 0.0, 0.0, 0.0, 0.0]  # theta = q_arte + DH_THETA0

ARTE_MASS = [191.865, 71.802, 111.5, 27.55, 5.705, 0.674]  # kg
ARTE_COM = [  # m, in DH frame i
    [-0.109, -0.099, 0.053],
    [-0.466, -0.001, -0.287],
    [-0.086, 0.032, 0.007],
    [0.0, 0.342, 0.011],
    [0.0, -0.015, 0.076],
    [0.0, 0.0, 0.010],
]
ARTE_INERTIA = [  # kg m^2: Ixx Iyy Izz Ixy Iyz Ixz, tensor elements about the DH ORIGIN
    [8.411, 9.434, 9.499, -2.810, 0.691, 1.396],
    [6.297, 28.162, 22.396, -0.049, -0.012, -9.398],
    [2.313, 3.367, 2.986, 0.467, 0.232, -0.285],
    [4.863, 0.072, 4.846, -0.002, 0.0, 0.0],
    [0.065, 0.058, 0.022, 0.0, 0.004, 0.0],
    [0.000768, 0.000767, 0.001368, 0.0, 0.0, 0.0],
]

# ---------------------------------------------------------------------------------------------
# ROS-Industrial fanuc_m710ic_support: joint origins (parent link frame), axes, limits.
JOINT_XYZ = [
    [0.0, 0.0, 0.565],
    [0.150, 0.0, 0.0],
    [0.0, 0.0, 0.870],
    [0.0, 0.0, 0.170],
    [1.016, 0.0, 0.0],
    [0.175, 0.0, 0.0],
]
JOINT_AXIS = [[0, 0, 1], [0, 1, 0], [0, -1, 0], [-1, 0, 0], [0, -1, 0], [-1, 0, 0]]
JOINT_LOWER = [-3.1415, -1.5707, -2.7925, -6.2830, -2.1816, -6.2831]  # rad
JOINT_UPPER = [3.1415, 2.3561, 4.8869, 6.2830, 2.1816, 6.2831]  # rad
JOINT_VELOCITY = [3.0543, 3.0543, 3.0543, 4.3633, 4.3633, 6.1959]  # rad/s
# Study, eq. (23): |tau_i| bounds, N m.
JOINT_EFFORT = [1000.0, 800.0, 500.0, 500.0, 100.0, 100.0]
# tool0: z out of the flange (+x of link_6 at q = 0), x up; ROS-I rpy = (pi, -pi/2, 0).
TOOL0_RPY = (PI, -PI / 2, 0.0)

# ---------------------------------------------------------------------------------------------
# Friction ESTIMATE: ABB IRB 2400 output-side identification (Obal & Gierlak 2025), scaled by
# 2.5 on joints 1-3 (heavier arm, larger reducers) and 1 on the wrist.
IRB2400_VISCOUS = [11.85, 8.32, 9.36, 7.12, 7.27, 2.32]  # N m s/rad
IRB2400_COULOMB = [24.2, 31.2, 16.9, 7.9, 13.7, 8.8]  # N m
FRICTION_SCALE = [2.5, 2.5, 2.5, 1.0, 1.0, 1.0]

# Study, section 4 (ARTE/DH joint convention assumed, see models/README.md).
PAPER_Q_INIT = [-PI / 2, 0.0, -PI / 2, -PI / 2, -PI / 2, -PI / 2]
PAPER_Q_FIN = [0.0, PI / 4, 0.0, PI / 2, PI / 2, PI / 2]


# --------------------------------------------------------------------------------- kinematics
def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_axis(axis, t):
    """Rodrigues: rotation by t about the unit vector axis."""
    k = np.asarray(axis, float)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(t) * kx + (1 - math.cos(t)) * kx @ kx


def rpy_matrix(r, p, y):
    """URDF convention: R = Rz(y) Ry(p) Rx(r)."""
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def homogeneous(rot=None, pos=None):
    t = np.eye(4)
    if rot is not None:
        t[:3, :3] = rot
    if pos is not None:
        t[:3, 3] = pos
    return t


def dh_fk(q_arte):
    """World poses of DH frames 1..6 (frame i is fixed to link i, origin on joint axis i+1)."""
    t = np.eye(4)
    frames = []
    for i in range(6):
        t = (t @ homogeneous(rot_z(q_arte[i] + DH_THETA0[i])) @ homogeneous(pos=[0, 0, DH_D[i]])
             @ homogeneous(pos=[DH_A[i], 0, 0]) @ homogeneous(rot_x(DH_ALPHA[i])))
        frames.append(t.copy())
    return frames


def urdf_fk(q_urdf):
    """World poses of URDF link_1..link_6 (origin at joint i, parallel to base at q = 0)."""
    t = np.eye(4)
    frames = []
    for i in range(6):
        t = t @ homogeneous(pos=JOINT_XYZ[i]) @ homogeneous(rot_axis(JOINT_AXIS[i], q_urdf[i]))
        frames.append(t.copy())
    return frames


# ------------------------------------------------------------------------------------ mapping
def link_offsets(s, o, qs, upto):
    """X_i = T_urdf_i^-1 T_dh_i for each q in qs, links 0..upto-1; None if not constant."""
    ref = None
    for q in qs:
        tu, td = urdf_fk(q), dh_fk(s * q + o)
        xs = [np.linalg.solve(tu[i], td[i]) for i in range(upto)]
        if ref is None:
            ref = xs
        elif any(np.abs(a - b).max() > 1e-9 for a, b in zip(xs, ref)):
            return None
    return ref


def mappings(qs):
    """All (s, o) with s_i in (+1, -1), o_i in (0, -pi/2, pi/2, pi), depth first, joint by joint.

    Joint i is accepted when X_1..X_i are constant over qs. The offset of joint i is pinned down
    only by link i+1 (a wrong o_i turns the following DH link), so a wrong early choice fails one
    level deeper and is pruned there.
    """
    signs, offsets = (1, -1), (0.0, -PI / 2, PI / 2, PI)

    def search(s, o):
        i = len(s)
        if i == 6:
            yield np.array(s, float), np.array(o)
            return
        for si, oi in itertools.product(signs, offsets):
            s_try, o_try = s + [si], o + [oi]
            pad = 5 - i
            if link_offsets(np.array(s_try + [1] * pad, float), np.array(o_try + [0.0] * pad),
                            qs, i + 1) is not None:
                yield from search(s_try, o_try)

    yield from search([], [])


def find_mapping(rng):
    """The first mapping in search order: zero offsets wherever kinematics allows, so that both
    descriptions share the physical zero of the arm. Kinematics alone fixes neither o_6 nor the
    wrist flip (o_4 + pi, -s_5, o_6 + pi); this rule does."""
    qs = rng.uniform(-PI, PI, size=(6, 6))
    found = list(mappings(qs))
    return found[0][0], found[0][1], len(found)


def snap(x, tol=1e-9):
    """Round to the nearest integer / micrometre if that close: removes cos(pi/2) residue."""
    r = np.where(np.abs(x - np.rint(x)) < tol, np.rint(x), x)
    r = np.where(np.abs(r * 1e6 - np.rint(r * 1e6)) < tol * 1e6, np.rint(r * 1e6) / 1e6, r)
    return r + 0.0  # no -0.0


# ------------------------------------------------------------------------------------ inertia
def arte_tensor(row):
    xx, yy, zz, xy, yz, xz = row
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]], float)


def shift_to_com(i_origin, mass, c):
    """Parallel-axis theorem: I_com = I_o - m (|c|^2 E - c c^T)."""
    c = np.asarray(c, float)
    return i_origin - mass * (c @ c * np.eye(3) - np.outer(c, c))


def convert(x_links):
    """COM and COM tensor of each link in its URDF frame."""
    out = []
    for i in range(6):
        r, p = x_links[i][:3, :3], x_links[i][:3, 3]
        c_dh = np.asarray(ARTE_COM[i], float)
        i_com_dh = shift_to_com(arte_tensor(ARTE_INERTIA[i]), ARTE_MASS[i], c_dh)
        out.append((ARTE_MASS[i], r @ c_dh + p, r @ i_com_dh @ r.T))
    return out


def is_physical(i_com):
    """Positive definite and principal moments satisfy the triangle inequality."""
    if np.abs(i_com - i_com.T).max() > 1e-12:
        return False
    e = np.linalg.eigvalsh(i_com)
    return e[0] > 0 and e[0] + e[1] >= e[2] * (1 - 1e-12)


# ----------------------------------------------------------------------------------- dynamics
def mass_gravity(frames, joint_frames, bodies):
    """M = sum m Jv^T Jv + Jw^T I Jw;  G = -sum m Jv^T g  (all in world coordinates).

    frames[i]: pose of the frame the body i is given in; joint_frames[j]: (origin, unit axis)
    of joint j in world; bodies[i] = (m, com in frame i, tensor about com in frame i).
    """
    n = len(joint_frames)
    m_mat, g_vec = np.zeros((n, n)), np.zeros(n)
    for i, (mass, com, i_com) in enumerate(bodies):
        rot, pos = frames[i][:3, :3], frames[i][:3, 3]
        c_w = pos + rot @ com
        jv, jw = np.zeros((3, n)), np.zeros((3, n))
        for j in range(i + 1):
            origin, axis = joint_frames[j]
            jv[:, j] = np.cross(axis, c_w - origin)
            jw[:, j] = axis
        i_w = rot @ i_com @ rot.T
        m_mat += mass * jv.T @ jv + jw.T @ i_w @ jw
        g_vec -= mass * jv.T @ GRAVITY
    return m_mat, g_vec


def dh_dynamics(q_arte):
    """Reference: straight from ARTE's raw table (tensor shifted to the COM in the DH frame)."""
    frames = dh_fk(q_arte)
    joints = [(np.zeros(3), np.array([0.0, 0.0, 1.0]))]
    joints += [(t[:3, 3], t[:3, 2]) for t in frames[:5]]
    bodies = [(ARTE_MASS[i], np.asarray(ARTE_COM[i], float),
               shift_to_com(arte_tensor(ARTE_INERTIA[i]), ARTE_MASS[i], ARTE_COM[i]))
              for i in range(6)]
    return mass_gravity(frames, joints, bodies)


def urdf_dynamics(q_urdf, bodies):
    frames = urdf_fk(q_urdf)
    joints = [(t[:3, 3], t[:3, :3] @ np.asarray(JOINT_AXIS[i], float))
              for i, t in enumerate(frames)]
    return mass_gravity(frames, joints, bodies)


# --------------------------------------------------------------------------------------- URDF
def fmt(values):
    return " ".join(repr(float(v)) for v in values)


def urdf_text(bodies, s, o):
    damping = [v * k for v, k in zip(IRB2400_VISCOUS, FRICTION_SCALE)]
    friction = [v * k for v, k in zip(IRB2400_COULOMB, FRICTION_SCALE)]
    lines = [
        '<?xml version="1.0"?>',
        "<!-- FANUC M-710iC/70, 6-DoF serial arm. GENERATED by scripts/arte_to_urdf.py; edit the",
        "     script, not this file. Sources and conventions: models/README.md.",
        "       geometry, position/velocity limits: ROS-Industrial fanuc_m710ic_support (m710ic50;",
        "         same arm as the /70). All frames parallel to base_link at q = 0: upper arm",
        "         vertical, forearm horizontal along +x.",
        "       effort: the study's torque bounds, eq. (23), N m.",
        "       inertial: ARTE M-710iC/50 table (standard DH), tensor moved from the DH origin to",
        "         the COM (parallel axis) and rotated into these link frames. Units m, kg, kg m^2.",
        "       damping (N m s/rad), friction (N m): ESTIMATES, ABB IRB 2400 identification x2.5",
        "         on joints 1-3, x1 on 4-6.",
        "     ARTE (DH) joint angles from these: q_arte = s .* q + o,",
        "       s = [%s], o = [%s] rad." % (", ".join("%+d" % v for v in s),
                                           ", ".join(_pi_str(v) for v in o)),
        "     base_link carries no inertial: it is fixed to the world and never moves. -->",
        '<robot name="fanuc_m710ic70">',
        '  <link name="base_link"/>',
    ]
    parent = "base_link"
    for i in range(6):
        mass, com, ic = bodies[i]
        link = "link_%d" % (i + 1)
        lines += [
            '  <joint name="joint_%d" type="revolute">' % (i + 1),
            '    <parent link="%s"/>' % parent,
            '    <child link="%s"/>' % link,
            '    <origin xyz="%s" rpy="0 0 0"/>' % " ".join(repr(v) for v in JOINT_XYZ[i]),
            '    <axis xyz="%s"/>' % " ".join(str(v) for v in JOINT_AXIS[i]),
            '    <limit lower="%r" upper="%r" effort="%r" velocity="%r"/>' % (
                JOINT_LOWER[i], JOINT_UPPER[i], JOINT_EFFORT[i], JOINT_VELOCITY[i]),
            '    <dynamics damping="%r" friction="%r"/>' % (round(damping[i], 6),
                                                          round(friction[i], 6)),
            "  </joint>",
            '  <link name="%s">' % link,
            "    <inertial>",
            "      <!-- ARTE link %d, COM and tensor about the COM in link_%d axes -->" % (i + 1,
                                                                                      i + 1),
            '      <origin xyz="%s" rpy="0 0 0"/>' % fmt(com),
            '      <mass value="%r"/>' % mass,
            '      <inertia ixx="%r" ixy="%r" ixz="%r" iyy="%r" iyz="%r" izz="%r"/>' % (
                ic[0, 0], ic[0, 1], ic[0, 2], ic[1, 1], ic[1, 2], ic[2, 2]),
            "    </inertial>",
            "  </link>",
        ]
        parent = link
    lines += [
        "  <!-- flange: mounting face of the J6 output, coincident with link_6 (ROS-I). -->",
        '  <joint name="joint_6-flange" type="fixed">',
        '    <parent link="link_6"/>',
        '    <child link="flange"/>',
        '    <origin xyz="0 0 0" rpy="0 0 0"/>',
        "  </joint>",
        '  <link name="flange"/>',
        "  <!-- tool0 (REP 199): z out of the flange, x up at q = 0; rpy = (pi, -pi/2, 0). -->",
        '  <joint name="flange-tool0" type="fixed">',
        '    <parent link="flange"/>',
        '    <child link="tool0"/>',
        '    <origin xyz="0 0 0" rpy="%s"/>' % fmt(TOOL0_RPY),
        "  </joint>",
        '  <link name="tool0"/>',
        "</robot>",
        "",
    ]
    return "\n".join(lines)


def _pi_str(v):
    k = v / (PI / 2)
    if abs(k - round(k)) < 1e-12:
        return {0: "0", 1: "pi/2", -1: "-pi/2", 2: "pi", -2: "-pi"}[int(round(k))]
    if abs(abs(v) - PI / 4) < 1e-12:
        return "-pi/4" if v < 0 else "pi/4"
    return repr(v)


def read_urdf_bodies(path):
    """(mass, com, tensor) of link_1..link_6 in link axes, as written in a URDF."""
    root = ET.parse(path).getroot()
    bodies = []
    for i in range(6):
        inertial = root.find("./link[@name='link_%d']/inertial" % (i + 1))
        xyz = [float(v) for v in inertial.find("origin").get("xyz").split()]
        rpy = [float(v) for v in inertial.find("origin").get("rpy").split()]
        t = inertial.find("inertia").attrib
        ic = np.array([[t["ixx"], t["ixy"], t["ixz"]], [t["ixy"], t["iyy"], t["iyz"]],
                       [t["ixz"], t["iyz"], t["izz"]]], float)
        r = rpy_matrix(*rpy)
        bodies.append((float(inertial.find("mass").get("value")), np.array(xyz), r @ ic @ r.T))
    return bodies


# ----------------------------------------------------------------------------- model checking
def check_models(directory):
    """Every <inertial> of every URDF: mass > 0, tensor PD, triangle inequality (about COM)."""
    ok = True
    for path in sorted(pathlib.Path(directory).glob("*.urdf")):
        root = ET.parse(path).getroot()
        n = 0
        for link in root.findall("link"):
            inertial = link.find("inertial")
            if inertial is None:
                continue
            n += 1
            mass = float(inertial.find("mass").get("value"))
            t = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
            ic = np.array([[t["ixx"], t["ixy"], t["ixz"]], [t["ixy"], t["iyy"], t["iyz"]],
                           [t["ixz"], t["iyz"], t["izz"]]])
            e = np.linalg.eigvalsh(ic)
            good = mass > 0 and is_physical(ic)
            ok &= good
            if not good:
                print("  %s: link %s: mass %g, principal moments %s: NOT PHYSICAL" % (
                    path.name, link.get("name"), mass, e))
        for joint in root.findall("joint"):
            axis = joint.find("axis")
            if axis is not None and joint.get("type") != "fixed":
                a = np.array([float(v) for v in axis.get("xyz").split()])
                if abs(np.linalg.norm(a) - 1) > 1e-12:
                    print("  %s: joint %s: axis not unit" % (path.name, joint.get("name")))
                    ok = False
        print("  %-24s %2d inertials checked" % (path.name, n))
    return ok


# --------------------------------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    repo = pathlib.Path(__file__).resolve().parent.parent
    ap.add_argument("--out", default=str(repo / "models" / "fanuc_m710ic70.urdf"))
    ap.add_argument("--check-only", action="store_true", help="verify, write nothing")
    ap.add_argument("--check-models", metavar="DIR", help="PD/triangle check of DIR/*.urdf")
    args = ap.parse_args()

    if args.check_models:
        ok = check_models(args.check_models)
        print("all inertials physical" if ok else "FAILED")
        return 0 if ok else 1

    rng = np.random.default_rng(20230920)
    s, o, n_found = find_mapping(rng)
    print("mapping q_arte = s*q_urdf + o:  s = %s  o = [%s]" % (
        s.astype(int).tolist(), ", ".join(_pi_str(v) for v in o)))
    print("kinematically equivalent mappings with offsets in k*pi/2: %d (wrist flip x o_6)"
          % n_found)

    qs = rng.uniform(-PI, PI, size=(50, 6))
    x_links = [snap(x) for x in link_offsets(s, o, qs, 6)]
    for i, x in enumerate(x_links):
        assert np.allclose(x[:3, :3] @ x[:3, :3].T, np.eye(3), atol=1e-14)
        print("X_%d: R rows %s, p = %s" % (i + 1, x[:3, :3].astype(int).tolist(),
                                           x[:3, 3].tolist()))

    bodies = convert(x_links)
    for i, (_, _, ic) in enumerate(bodies):
        assert is_physical(ic), "link %d tensor not physical" % (i + 1)

    # Self-check 1: DH frame i = URDF link i * X_i; frame-6 origin = flange, for random q.
    # Self-check 2: M, G from the raw ARTE table == M, G from the converted numbers (mapped).
    sm = np.diag(s)
    worst_fk = worst_m = worst_g = 0.0
    for q in rng.uniform(-PI, PI, size=(500, 6)):
        qa = s * q + o
        tu, td = urdf_fk(q), dh_fk(qa)
        worst_fk = max(worst_fk, max(np.abs(tu[i] @ x_links[i] - td[i]).max() for i in range(6)))
        m_dh, g_dh = dh_dynamics(qa)
        m_u, g_u = urdf_dynamics(q, bodies)
        worst_m = max(worst_m, np.linalg.norm(m_u - sm @ m_dh @ sm) / np.linalg.norm(m_dh))
        worst_g = max(worst_g, np.linalg.norm(g_u - sm @ g_dh) / max(np.linalg.norm(g_dh), 1))
    print("self-check over 500 q: FK %.1e m, M %.1e rel, G %.1e rel" % (worst_fk, worst_m,
                                                                         worst_g))
    assert worst_fk < 1e-12 and worst_m < 1e-12 and worst_g < 1e-12

    # The study's trajectory, taken in ARTE's convention, expressed in URDF q.
    q_init_u = s * (np.array(PAPER_Q_INIT) - o)
    q_fin_u = s * (np.array(PAPER_Q_FIN) - o)
    print("paper q_init -> URDF q = [%s]" % ", ".join(_pi_str(v) for v in q_init_u))
    print("paper q_fin  -> URDF q = [%s]" % ", ".join(_pi_str(v) for v in q_fin_u))
    _, g_fin = urdf_dynamics(q_fin_u, bodies)
    print("G(q_fin) URDF convention [N m] = %s" % np.array2string(g_fin, precision=2))
    peak = np.zeros(6)
    for t in np.linspace(0.0, 1.0, 2001):
        p = 10 * t**3 - 15 * t**4 + 6 * t**5  # eq. (24)
        _, g = urdf_dynamics(q_init_u + p * (q_fin_u - q_init_u), bodies)
        peak = np.maximum(peak, np.abs(g))
    print("max |G| along eq. (24) path [N m] = %s" % np.array2string(peak, precision=2))
    print("limits eq. (23)                [N m] = %s" % JOINT_EFFORT)

    text = urdf_text(bodies, s, o)
    if args.check_only:
        with open(args.out) as f:
            same = f.read() == text
        print("%s is %s" % (args.out, "up to date" if same else "OUT OF DATE"))
        return 0 if same else 1
    with open(args.out, "w") as f:
        f.write(text)
    # Round trip: the written numbers reproduce the conversion.
    back = read_urdf_bodies(args.out)
    err = max(max(abs(a[0] - b[0]), np.abs(a[1] - b[1]).max(), np.abs(a[2] - b[2]).max())
              for a, b in zip(back, bodies))
    print("wrote %s (round-trip error %.1e)" % (args.out, err))
    assert err < 1e-12
    return 0


if __name__ == "__main__":
    sys.exit(main())
