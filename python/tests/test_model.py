"""fopid.Model: generated vs templated dynamics, and the defining properties of M, C, G."""

import shutil

import numpy as np
import pytest

import fopid
from conftest import ARM7, FANUC, PLANAR, REPO

RNG = np.random.default_rng(20231)


def states(n, count=5):
    for _ in range(count):
        yield (RNG.uniform(-np.pi, np.pi, n), RNG.uniform(-2.0, 2.0, n), RNG.uniform(-5.0, 5.0, n))


def close(a, b, tol=1e-12):
    """Equal to `tol` relative to the larger magnitude involved (at least 1)."""
    scale = max(1.0, float(np.max(np.abs(a))), float(np.max(np.abs(b))))
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * scale)


def check_properties(robot):
    n = robot.dof
    for q, qd, qdd in states(n):
        M = robot.mass_matrix(q)
        assert M.shape == (n, n)
        close(M, M.T)
        assert np.all(np.linalg.eigvalsh(M) > 0)
        b = robot.bias(q, qd)
        g = robot.gravity(q)
        C = robot.coriolis_matrix(q, qd)
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert b.shape == g.shape == tau.shape == (n,)
        assert C.shape == (n, n)
        close(robot.bias(q, np.zeros(n)), g)
        close(C @ qd, b - g, 1e-10)
        close(tau, M @ qdd + b, 1e-10)
        close(tau, M @ qdd + C @ qd + g, 1e-10)
        # Ṁ − 2C is skew-symmetric; Ṁ = dM/dt along q̇ by central differences (error ~h²).
        h = 1e-6
        Mdot = (robot.mass_matrix(q + h * qd) - robot.mass_matrix(q - h * qd)) / (2 * h)
        S = Mdot - 2 * C
        close(S, -S.T, 1e-6)


def compiled_in(urdf):
    return urdf.stem in fopid.compiled_models


@pytest.mark.parametrize("urdf", [FANUC, ARM7, PLANAR])
@pytest.mark.parametrize("templated", [False, True])
def test_properties(urdf, templated):
    robot = fopid.Model(str(urdf), templated=templated)
    # A model not compiled in is JIT-compiled (into the test's FOPID_CACHE_DIR).
    assert robot.implementation == ("templated" if templated else "generated")
    expected = "templated" if templated else ("compiled-in" if compiled_in(urdf) else "jit")
    assert robot.code_source == expected
    check_properties(robot)


def test_the_default_models_are_compiled_in():
    # FOPID_COMPILED_MODELS' default: the models the shipped scenarios use.
    assert compiled_in(FANUC) and compiled_in(PLANAR)


@pytest.mark.parametrize("urdf", [FANUC, PLANAR])
def test_generated_matches_templated(urdf):
    gen = fopid.Model(urdf)
    tem = fopid.Model(urdf, templated=True)
    assert gen.implementation == "generated" and tem.implementation == "templated"
    assert gen.joint_names == tem.joint_names
    np.testing.assert_array_equal(gen.effort_limit, tem.effort_limit)
    for q, qd, qdd in states(gen.dof, 10):
        close(gen.mass_matrix(q), tem.mass_matrix(q))
        close(gen.bias(q, qd), tem.bias(q, qd))
        close(gen.gravity(q), tem.gravity(q))
        close(gen.coriolis_matrix(q, qd), tem.coriolis_matrix(q, qd))
        close(gen.inverse_dynamics(q, qd, qdd), tem.inverse_dynamics(q, qd, qdd))


def test_unregistered_file_is_jit_compiled(tmp_path):
    # Same bytes, another stem: not one of the compiled-in models.
    copy = tmp_path / "my_arm.urdf"
    shutil.copy(ARM7, copy)
    robot = fopid.Model(copy)
    assert robot.implementation == "generated" and robot.code_source == "jit"
    reference = fopid.Model(ARM7)
    for q, qd, qdd in states(robot.dof):
        close(robot.inverse_dynamics(q, qd, qdd), reference.inverse_dynamics(q, qd, qdd))


def test_fanuc_basics():
    robot = fopid.Model(FANUC)
    assert robot.dof == 6
    assert robot.joint_names == [f"joint_{i}" for i in range(1, 7)]
    assert "fanuc_m710ic70" in fopid.compiled_models
    np.testing.assert_array_equal(robot.effort_limit, [1000, 800, 500, 500, 100, 100])
    # At the zero pose joint 1 (vertical axis) carries no gravity torque.
    assert abs(robot.gravity(np.zeros(6))[0]) < 1e-9
    # Integer lists are accepted.
    np.testing.assert_array_equal(robot.mass_matrix([0] * 6), robot.mass_matrix(np.zeros(6)))
    assert "generated" in repr(robot)


def test_sub_chains():
    full = fopid.Model(FANUC)
    # Any chain other than the URDF's default one (root/tip given, locks) is not the compiled-in
    # code's: it is JIT-compiled.
    same = fopid.Model(FANUC, root="base_link", tip="tool0")
    assert same.implementation == "generated" and same.code_source == "jit"
    for q, qd, _ in states(6):
        close(full.mass_matrix(q), same.mass_matrix(q))
        close(full.bias(q, qd), same.bias(q, qd))
    # The wrist alone: its mass matrix is the full arm's lower-right block, whatever q1..q3
    # (that block depends only on bodies 4..6 and their joints, not on the wrist's base pose).
    wrist = fopid.Model(FANUC, root="link_3", tip="tool0")
    assert wrist.code_source == "jit"
    assert wrist.joint_names == ["joint_4", "joint_5", "joint_6"]
    for q, _, _ in states(6):
        close(full.mass_matrix(q)[3:, 3:], wrist.mass_matrix(q[3:]))
    check_properties(wrist)
    # Cutting the arm at link_3 locks joints 4..6 at 0 (the wrist is lumped into body 3): the
    # full arm's upper-left block with the wrist at 0.
    upper = fopid.Model(FANUC, tip="link_3")
    assert upper.joint_names == ["joint_1", "joint_2", "joint_3"]
    for q, _, _ in states(6):
        q[3:] = 0.0
        close(full.mass_matrix(q)[:3, :3], upper.mass_matrix(q[:3]))
    with pytest.raises(ValueError, match="no_such_link"):
        fopid.Model(FANUC, tip="no_such_link")


def test_lock():
    full = fopid.Model(FANUC)
    assert fopid.Model(FANUC, lock=None).implementation == "generated"
    assert fopid.Model(FANUC, lock={}).implementation == "generated"
    # joint_5 locked at 0.4: the arm without it, as if the URDF had it fixed there. M of the
    # reduced arm is M of the full arm with q5 = 0.4, without joint 5's row and column (the
    # rigid-body M of the remaining joints does not depend on whether joint 5 could move).
    locked = fopid.Model(FANUC, lock={"joint_5": 0.4})
    assert locked.code_source == "jit"
    assert locked.joint_names == ["joint_1", "joint_2", "joint_3", "joint_4", "joint_6"]
    keep = [0, 1, 2, 3, 5]
    for q, qd, _ in states(6):
        q[4] = 0.4
        qd[4] = 0.0
        close(full.mass_matrix(q)[np.ix_(keep, keep)], locked.mass_matrix(q[keep]))
        close(full.gravity(q)[keep], locked.gravity(q[keep]))
        close(full.bias(q, qd)[keep], locked.bias(q[keep], qd[keep]))
    check_properties(locked)
    # The lock value matters.
    other = fopid.Model(FANUC, lock={"joint_5": -0.4})
    assert np.max(np.abs(other.mass_matrix(np.zeros(5)) - locked.mass_matrix(np.zeros(5)))) > 1e-3
    with pytest.raises(ValueError, match="joint 'joint_9': --lock names no joint of this URDF"):
        fopid.Model(FANUC, lock={"joint_9": 0.0})
    with pytest.raises(ValueError, match="joint 'joint_2': --lock value 3 is outside the joint's limits"):
        fopid.Model(FANUC, lock={"joint_2": 3.0})
    with pytest.raises(ValueError, match="lock: expected a dict"):
        fopid.Model(FANUC, lock=["joint_4"])
    with pytest.raises(ValueError, match=r"lock\['joint_4'\]: expected a number"):
        fopid.Model(FANUC, lock={"joint_4": "fast"})
    with pytest.raises(ValueError, match=r"lock\['joint_4'\]: must be finite"):
        fopid.Model(FANUC, lock={"joint_4": float("nan")})


def test_allow_nonphysical_inertia():
    triangle = REPO / "tests" / "data" / "bad_urdf" / "triangle_inequality.urdf"
    with pytest.raises(ValueError, match="pass --allow-nonphysical-inertia"):
        fopid.Model(triangle)
    robot = fopid.Model(triangle, allow_nonphysical_inertia=True)
    close(robot.mass_matrix([0.3]), np.array([[3.0]]))


def test_bad_models(tmp_path):
    with pytest.raises(ValueError, match="missing.urdf"):
        fopid.Model(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/></robot>")
    with pytest.raises(ValueError, match="bad.urdf"):
        fopid.Model(bad)


@pytest.mark.parametrize(
    "method,args",
    [
        ("mass_matrix", ("q",)),
        ("bias", ("q", "qd")),
        ("gravity", ("q",)),
        ("coriolis_matrix", ("q", "qd")),
        ("inverse_dynamics", ("q", "qd", "qdd")),
    ],
)
def test_bad_arrays(method, args):
    robot = fopid.Model(PLANAR)
    good = np.zeros(2)
    fn = getattr(robot, method)
    for k, name in enumerate(args):
        for bad, reason in [
            (np.zeros(3), "shape"),
            (np.zeros((2, 1)), "shape"),
            (np.float64(1.0), "shape"),
            (np.array([0.0, np.nan]), "finite"),
            (np.array([np.inf, 0.0]), "finite"),
            (["a", "b"], "dtype"),
            (None, "dtype"),
            (np.array([1 + 2j, 0]), "dtype"),
        ]:
            values = [good] * len(args)
            values[k] = bad
            with pytest.raises(ValueError, match=f"^{name}: .*{reason}"):
                fn(*values)
