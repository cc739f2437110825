// Independent check of models/fanuc_m710ic70.urdf against its source, ARTE's M-710iC/50 table.
//
// The reference side never reads the URDF: it takes ARTE's raw numbers (standard DH, COM in
// the DH frame, inertia tensor about the DH frame ORIGIN), builds
//   M(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_c,i R_i^T Jw_i,   G(q) = -sum_i m_i Jv_i^T g
// with g = (0, 0, -9.81) m/s^2, and maps it to URDF joint angles with
//   q_arte = s .* q + o   =>   M_urdf = S M_arte S,  G_urdf = S G_arte,   S = diag(s)
// (torque is dV/dq, so a flipped joint flips its row and column). The other side is KDL
// (kdl_parser -> KDL::Chain base_link -> tool0 -> ChainDynParam) on the URDF file. Agreement
// to 1e-9 over random q proves the conversion (frame rotation, parallel-axis shift, mapping);
// SensitivityTest shows that the comparison would catch each plausible mistake.
#include <algorithm>
#include <array>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;  // m/s^2
constexpr int kDof = 6;

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// ---- ARTE robots/FANUC/M_710iC_50/parameters.m --------------------------------------------
// Standard DH: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta = q_arte + theta0.
struct DhRow {
  double d, a, alpha, theta0;  // m, m, rad, rad
};
constexpr std::array<DhRow, kDof> kDh{{{0.565, 0.15, kPi / 2, kPi / 2},
                                       {0.0, 0.87, 0.0, kPi / 2},
                                       {0.0, 0.17, kPi / 2, 0.0},
                                       {1.016, 0.0, kPi / 2, 0.0},
                                       {0.0, 0.0, -kPi / 2, 0.0},
                                       {0.175, 0.0, 0.0, 0.0}}};

struct ArteLink {
  double mass;                  // kg
  std::array<double, 3> com;    // m, in DH frame i
  std::array<double, 6> inert;  // kg m^2: Ixx Iyy Izz Ixy Iyz Ixz about the DH ORIGIN
};
constexpr std::array<ArteLink, kDof> kArte{{
    {191.865, {-0.109, -0.099, 0.053}, {8.411, 9.434, 9.499, -2.810, 0.691, 1.396}},
    {71.802, {-0.466, -0.001, -0.287}, {6.297, 28.162, 22.396, -0.049, -0.012, -9.398}},
    {111.5, {-0.086, 0.032, 0.007}, {2.313, 3.367, 2.986, 0.467, 0.232, -0.285}},
    {27.55, {0.0, 0.342, 0.011}, {4.863, 0.072, 4.846, -0.002, 0.0, 0.0}},
    {5.705, {0.0, -0.015, 0.076}, {0.065, 0.058, 0.022, 0.0, 0.004, 0.0}},
    {0.674, {0.0, 0.0, 0.010}, {0.000768, 0.000767, 0.001368, 0.0, 0.0, 0.0}},
}};

// ---- Joint mapping, models/README.md: q_arte = s .* q_urdf + o ----------------------------
// ARTE's zero faces +y (theta1 offset pi/2), ROS-I's faces +x: o_1 = -pi/2. Signs follow
// z_(i-1) of DH vs. the URDF axis (z, y, -y, -x, -y, -x).
constexpr std::array<double, kDof> kSign{1, -1, 1, -1, -1, -1};
constexpr std::array<double, kDof> kOffset{-kPi / 2, 0, 0, 0, 0, 0};

// What the reference computation may get wrong on purpose (SensitivityTest).
struct Variant {
  std::array<double, kDof> sign = kSign;
  std::array<double, kDof> offset = kOffset;
  bool parallel_axis = true;  // false: treat ARTE's tensor as if it were about the COM
};

Eigen::Isometry3d dh(double theta, const DhRow& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(r.a, 0, r.d));  // Tz(d) Tx(a) commute
  t.rotate(Eigen::AngleAxisd(r.alpha, Eigen::Vector3d::UnitX()));
  return t;
}

Vec6 to_arte(const Vec6& q, const Variant& v) {
  Vec6 qa;
  for (int i = 0; i < kDof; ++i) qa[i] = v.sign[i] * q[i] + v.offset[i];
  return qa;
}

// World poses of DH frames 0..6 (frame i rides on link i; frame 0 = base).
std::array<Eigen::Isometry3d, kDof + 1> dh_frames(const Vec6& q_arte) {
  std::array<Eigen::Isometry3d, kDof + 1> t;
  t[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kDof; ++i) t[i + 1] = t[i] * dh(q_arte[i] + kDh[i].theta0, kDh[i]);
  return t;
}

Eigen::Matrix3d com_tensor(const ArteLink& l, bool parallel_axis) {
  const auto& v = l.inert;
  Eigen::Matrix3d i_o;
  i_o << v[0], v[3], v[5], v[3], v[1], v[4], v[5], v[4], v[2];
  if (!parallel_axis) return i_o;
  const Eigen::Vector3d c(l.com[0], l.com[1], l.com[2]);
  // Parallel-axis theorem: I_com = I_o - m (|c|^2 E - c c^T).
  return i_o - l.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

struct Dynamics {
  Mat6 m;
  Vec6 g;
};

// M(q), G(q) in URDF joint coordinates, computed from ARTE's table only.
Dynamics reference(const Vec6& q_urdf, const Variant& v = {}) {
  const auto t = dh_frames(to_arte(q_urdf, v));
  const Eigen::Vector3d gravity(0, 0, -kG);
  Dynamics a{Mat6::Zero(), Vec6::Zero()};
  for (int i = 0; i < kDof; ++i) {  // body i+1 rides on DH frame t[i+1]
    const ArteLink& l = kArte[i];
    const Eigen::Matrix3d r = t[i + 1].linear();
    const Eigen::Vector3d c = t[i + 1] * Eigen::Vector3d(l.com[0], l.com[1], l.com[2]);
    const Eigen::Matrix3d i_w = r * com_tensor(l, v.parallel_axis) * r.transpose();
    Eigen::Matrix<double, 3, kDof> jv = Eigen::Matrix<double, 3, kDof>::Zero();
    Eigen::Matrix<double, 3, kDof> jw = Eigen::Matrix<double, 3, kDof>::Zero();
    for (int j = 0; j <= i; ++j) {  // joint j+1 turns about z of DH frame j
      const Eigen::Vector3d z = t[j].linear().col(2);
      jv.col(j) = z.cross(c - t[j].translation());
      jw.col(j) = z;
    }
    a.m += l.mass * jv.transpose() * jv + jw.transpose() * i_w * jw;
    a.g -= l.mass * jv.transpose() * gravity;
  }
  const Eigen::DiagonalMatrix<double, kDof> s(Vec6(v.sign.data()));
  return {s * a.m * s, s * a.g};
}

std::string model_path() {
  return std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf";
}

class ArteConversion : public ::testing::Test {
 protected:
  void SetUp() override {
    KDL::Tree tree;
    ASSERT_TRUE(kdl_parser::treeFromFile(model_path(), tree)) << model_path();
    ASSERT_TRUE(tree.getChain("base_link", "tool0", chain_));
    ASSERT_TRUE(tree.getChain("base_link", "flange", flange_chain_));
    ASSERT_EQ(chain_.getNrOfJoints(), static_cast<unsigned>(kDof));
  }

  Dynamics kdl(const Vec6& q) {
    KDL::ChainDynParam dyn(chain_, KDL::Vector(0, 0, -kG));
    KDL::JntArray jq(kDof), jg(kDof);
    jq.data = q;
    KDL::JntSpaceInertiaMatrix h(kDof);
    EXPECT_GE(dyn.JntToMass(jq, h), 0);
    EXPECT_GE(dyn.JntToGravity(jq, jg), 0);
    return {h.data, jg.data};
  }

  KDL::Frame tool0(const Vec6& q) {
    KDL::ChainFkSolverPos_recursive fk(chain_);
    KDL::JntArray jq(kDof);
    jq.data = q;
    KDL::Frame f;
    EXPECT_GE(fk.JntToCart(jq, f), 0);
    return f;
  }

  // Largest relative (Frobenius / 2-norm) mismatch of reference vs. KDL over n random q.
  std::pair<double, double> worst_mismatch(int n, const Variant& v = {}) {
    std::mt19937 rng(20230920);
    std::uniform_real_distribution<double> u(-kPi, kPi);
    double em = 0, eg = 0;
    for (int k = 0; k < n; ++k) {
      Vec6 q;
      for (auto& x : q) x = u(rng);
      const Dynamics r = reference(q, v), d = kdl(q);
      em = std::max(em, (d.m - r.m).norm() / r.m.norm());
      eg = std::max(eg, (d.g - r.g).norm() / std::max(r.g.norm(), 1.0));  // 1 N m floor
    }
    return {em, eg};
  }

  KDL::Chain chain_, flange_chain_;
};

TEST_F(ArteConversion, MassMatrixAndGravityMatchArteTable) {
  const auto [em, eg] = worst_mismatch(500);
  std::ostringstream os;
  os << std::scientific << "M " << em << ", G " << eg;
  RecordProperty("worst_relative_error", os.str());
  EXPECT_LT(em, 1e-9) << "M(q): URDF inertials disagree with ARTE's table";
  EXPECT_LT(eg, 1e-9) << "G(q): URDF masses/COMs disagree with ARTE's table";
}

// The comparison must be able to fail: each plausible slip lands far above the 1e-9 bound.
TEST_F(ArteConversion, SensitivityTest) {
  constexpr double kDetected = 1e-6;  // 1000x the acceptance bound
  Variant no_shift;
  no_shift.parallel_axis = false;  // ARTE tensor used as if about the COM (as ARTE's own NE)
  EXPECT_GT(worst_mismatch(20, no_shift).first, kDetected);

  for (int i = 0; i < kDof; ++i) {
    Variant flipped;
    flipped.sign[i] = -flipped.sign[i];
    const auto [em, eg] = worst_mismatch(20, flipped);
    EXPECT_GT(std::max(em, eg), kDetected) << "sign of joint " << i + 1 << " not detected";
  }
  // o_1 turns the whole arm about the gravity axis, to which M and G are blind (DhOrigins-
  // MatchUrdf pins it). o_6 only turns link 6 about its own axis (COM on it, Ixx - Iyy =
  // 1e-6 kg m^2): a convention the dynamics barely sees. Joints 2-5 change the geometry.
  for (int i = 1; i < kDof - 1; ++i) {
    Variant shifted;
    shifted.offset[i] += kPi / 2;
    const auto [em, eg] = worst_mismatch(20, shifted);
    EXPECT_GT(std::max(em, eg), kDetected) << "offset of joint " << i + 1 << " not detected";
  }
}

// The study's end pose, in ARTE's convention q_fin = [0, pi/4, 0, pi/2, pi/2, pi/2], is
// q = [pi/2, -pi/4, 0, -pi/2, -pi/2, -pi/2] here; its holding torques exceed eq. (23) on J2.
TEST_F(ArteConversion, GravityAtPaperFinalPose) {
  const Vec6 q_fin_arte(0, kPi / 4, 0, kPi / 2, kPi / 2, kPi / 2);
  Vec6 q;
  for (int i = 0; i < kDof; ++i) q[i] = kSign[i] * (q_fin_arte[i] - kOffset[i]);
  EXPECT_NEAR(q[0], kPi / 2, 1e-15);
  EXPECT_NEAR(q[1], -kPi / 4, 1e-15);
  const Vec6 g = kdl(q).g;
  EXPECT_NEAR(g[1], 876.1596, 1e-3);  // N m; bound 800
  EXPECT_NEAR(g[2], 202.2186, 1e-3);  // N m; bound 500
  EXPECT_NEAR(g[0], 0.0, 1e-9);       // vertical axis: no gravity torque
}

// Flange position by hand from the ROS-I joint origins (m). At q = 0 every frame is parallel
// to the base; J2 at (0.15, 0, 0.565), J3 0.87 above, J4 axis 0.17 above J3, wrist 1.016 along
// +x, flange 0.175 further.
TEST_F(ArteConversion, FlangePositionByHand) {
  struct Case {
    Vec6 q;
    Eigen::Vector3d p;
  };
  const Case cases[] = {
      // q = 0: x = 0.15 + 1.016 + 0.175, z = 0.565 + 0.87 + 0.17.
      {Vec6::Zero(), {0.15 + 1.016 + 0.175, 0, 0.565 + 0.87 + 0.17}},
      // q2 = +pi/2 about +y tips the upper arm forward (z -> +x, x -> -z): elbow at
      // (0.15 + 0.87, 0, 0.565), offset 0.17 along +x, forearm + flange 1.191 down.
      {(Vec6() << 0, kPi / 2, 0, 0, 0, 0).finished(),
       {0.15 + 0.87 + 0.17, 0, 0.565 - 1.016 - 0.175}},
      // q3 = +pi/2 about -y raises the forearm (x -> +z, z -> -x): elbow at (0.15, 0, 1.435),
      // offset 0.17 along -x, 1.191 up; then q1 = +pi/2 turns (x, y) -> (-y, x).
      {(Vec6() << kPi / 2, 0, kPi / 2, 0, 0, 0).finished(),
       {0, 0.15 - 0.17, 0.565 + 0.87 + 1.016 + 0.175}},
      // q4 = +pi/2 about -x turns the J5 axis (-y) into +z; q5 = +pi/2 then swings the
      // 0.175 flange offset from +x to +y around the wrist centre (1.166, 0, 1.605).
      {(Vec6() << 0, 0, 0, kPi / 2, kPi / 2, 0).finished(), {0.15 + 1.016, 0.175, 1.605}},
  };
  for (const Case& c : cases) {
    KDL::ChainFkSolverPos_recursive fk(flange_chain_);
    KDL::JntArray jq(kDof);
    jq.data = c.q;
    KDL::Frame f;
    ASSERT_GE(fk.JntToCart(jq, f), 0);
    const Eigen::Vector3d p(f.p.x(), f.p.y(), f.p.z());
    EXPECT_LT((p - c.p).norm(), 1e-12)
        << "q = " << c.q.transpose() << "\nKDL " << p.transpose() << "\nhand " << c.p.transpose();
  }
}

// tool0 (REP 199): z out of the flange (+x at q = 0), x up.
TEST_F(ArteConversion, Tool0Orientation) {
  const KDL::Frame f = tool0(Vec6::Zero());
  EXPECT_LT((f.M.UnitZ() - KDL::Vector(1, 0, 0)).Norm(), 1e-12);
  EXPECT_LT((f.M.UnitX() - KDL::Vector(0, 0, 1)).Norm(), 1e-12);
}

// ARTE's DH frame 4 (wrist centre, on the J5 axis) and frame 6 (flange) coincide with the
// URDF's link_5 and flange origins at every mapped q: the mapping is right for kinematics.
TEST_F(ArteConversion, DhOriginsMatchUrdf) {
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(model_path(), tree));
  KDL::Chain to_link5;
  ASSERT_TRUE(tree.getChain("base_link", "link_5", to_link5));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int k = 0; k < 200; ++k) {
    Vec6 q;
    for (auto& x : q) x = u(rng);
    const auto t = dh_frames(to_arte(q, {}));
    KDL::JntArray jq(kDof), jq5(5);
    jq.data = q;
    jq5.data = q.head<5>();
    KDL::Frame f6, f5;
    KDL::ChainFkSolverPos_recursive(flange_chain_).JntToCart(jq, f6);
    KDL::ChainFkSolverPos_recursive(to_link5).JntToCart(jq5, f5);
    EXPECT_LT((Eigen::Vector3d(f6.p.data) - t[6].translation()).norm(), 1e-12);
    EXPECT_LT((Eigen::Vector3d(f5.p.data) - t[4].translation()).norm(), 1e-12);
  }
}

}  // namespace
