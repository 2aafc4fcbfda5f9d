// Times Pinocchio on ergo's presets and workloads (benches/workloads/mod.rs),
// f64, at ergo's posture(0). Models and their configuration maps come from
// export_models.py (build/). Prints `<preset> <workload> <ns_per_call>`, the
// median over 15 repetitions of 20000 calls; the correctness check of the
// sagittal and whole_body results (vs. build/<preset>.expect) goes to stderr.
//
// Usage: bench <build dir>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "pinocchio/algorithm/center-of-mass.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/serialization.hpp"

namespace pin = pinocchio;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Matrix6x = pin::Data::Matrix6x;

// --- timing ---------------------------------------------------------------

// The compiler must assume `p`'s memory is read and written here.
static inline void escape(const void* p) { asm volatile("" : : "g"(p) : "memory"); }
static volatile double sink;

template <class F>
double median_ns(F&& f) {
  constexpr int reps = 15, calls = 20000;
  for (int i = 0; i < calls; ++i) sink = f();  // warm-up
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) sink = f();
    auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[reps / 2];
}

// --- models ---------------------------------------------------------------

struct Mapped {
  pin::Model model;
  std::vector<int> idx_q, idx_v;  // per ergo joint
  std::map<std::string, pin::FrameIndex> frames;
  pin::JointIndex foot_joint = 0, hand_joint = 0;  // carrying the right foot / hand link
};

static Mapped load(const std::string& stem) {
  Mapped m;
  m.model.loadFromText(stem + ".txt");
  std::ifstream in(stem + ".map");
  std::string line, key;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    s >> key;
    int v;
    if (key == "idx_q") while (s >> v) m.idx_q.push_back(v);
    if (key == "idx_v") while (s >> v) m.idx_v.push_back(v);
    if (key == "foot_joint_right") s >> m.foot_joint;
    if (key == "hand_joint_right") s >> m.hand_joint;
    if (key == "frame") { std::string name; s >> name >> v; m.frames[name] = v; }
  }
  return m;
}

// ergo's posture(0): free-flyer [x y z qx qy qz qw] at `pos`/`rot`, joints q_i.
static VectorXd configuration(const Mapped& m, const Vector3d& pos, const Eigen::Matrix3d& rot) {
  VectorXd c = VectorXd::Zero(m.model.nq);
  c.head<3>() = pos;
  c.segment<4>(3) = Eigen::Quaterniond(rot).coeffs();
  for (size_t i = 0; i < m.idx_q.size(); ++i) c[m.idx_q[i]] = 0.9 * std::sin((i + 1.0) * 0.37);
  return c;
}

static std::vector<double> read_expect(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line, k;
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    s >> k;
    double v;
    if (k == key) while (s >> v) out.push_back(v);
  }
  return out;
}

static double check(const char* preset, const char* what, const std::vector<double>& got,
                    const std::vector<double>& want) {
  double err = got.size() == want.size() ? 0.0 : INFINITY;
  std::fprintf(stderr, "%s %s:", preset, what);
  for (size_t i = 0; i < got.size(); ++i) {
    std::fprintf(stderr, " %.6f", got[i]);
    if (i < want.size()) err = std::max(err, std::abs(got[i] - want[i]));
  }
  std::fprintf(stderr, "\n%s %s: max |C++ - python| = %.1e\n", preset, what, err);
  return err;
}

// --- workloads --------------------------------------------------------------

static bool run(const std::string& dir, const char* preset) {
  const Mapped fm = load(dir + "/" + preset + "_floating");
  const Mapped rm = load(dir + "/" + preset + "_rfoot");
  pin::Data fd(fm.model), rd(rm.model);
  const pin::Model &F = fm.model, &R = rm.model;

  const double roll = 0.05 * std::sin(1.0), pitch = 0.3 * std::sin(0.0), yaw = 0.2;
  const Eigen::Matrix3d base_rot = (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(roll, Vector3d::UnitX())).toRotationMatrix();
  const VectorXd q = configuration(fm, Vector3d(0.1, -0.05, 0.95), base_rot);
  const Vector3d g = F.gravity.linear();

  // The rooted model's free-flyer: the right foot link's world pose (not timed).
  pin::forwardKinematics(F, fd, q);
  const pin::SE3 foot = fd.oMi[fm.foot_joint];
  const VectorXd rq = configuration(rm, foot.translation(), foot.rotation());

  const pin::FrameIndex hand = fm.frames.at("hand_right");
  std::vector<pin::FrameIndex> contacts;
  for (auto& [name, id] : fm.frames) contacts.push_back(id);
  Matrix6x jh = Matrix6x::Zero(6, F.nv);  // getFrameJacobian writes only the supporting columns
  std::vector<Matrix6x> jc(contacts.size(), Matrix6x::Zero(6, F.nv));
  const Vector3d hand_force(10.0, 0.0, -20.0);
  VectorXd gravity(F.nv), tau(F.nv);

  // bundle: computeJointJacobians is FK (oMi) plus every joint's Jacobian in one
  // pass; updateFramePlacements gives all frames (oMf); the hand Jacobian is then
  // a translation of data.J; jacobianCenterOfMass(model, data) reuses oMi for the
  // CoM and its Jacobian. G(q) is either Pinocchio's gravity pass
  // (computeGeneralizedGravity, a second tree pass) or, for the whole-body
  // potential V = -M g.c(q), G = -M Jcom^T g, identical and cheaper.
  auto bundle = [&](bool rnea_gravity) {
    escape(q.data());
    pin::computeJointJacobians(F, fd, q);
    pin::updateFramePlacements(F, fd);
    pin::getFrameJacobian(F, fd, hand, pin::LOCAL_WORLD_ALIGNED, jh);
    pin::jacobianCenterOfMass(F, fd, false);
    if (rnea_gravity) gravity = pin::computeGeneralizedGravity(F, fd, q);
    else gravity.noalias() = -fd.mass[0] * (fd.Jcom.transpose() * g);
    tau = gravity;
    tau.noalias() -= jh.topRows<3>().transpose() * hand_force;
    escape(tau.data());
    return tau[0] + fd.com[0][0] + fd.oMf[hand].translation()[0];
  };

  // fk_all_jacobians: one FK + joint-Jacobian pass, all frames, then each contact
  // frame's LOCAL_WORLD_ALIGNED Jacobian from data.J.
  auto fk_all_jacobians = [&] {
    escape(q.data());
    pin::computeJointJacobians(F, fd, q);
    pin::updateFramePlacements(F, fd);
    double acc = 0.0;
    for (size_t k = 0; k < contacts.size(); ++k) {
      pin::getFrameJacobian(F, fd, contacts[k], pin::LOCAL_WORLD_ALIGNED, jc[k]);
      acc += jc[k](0, 6);
    }
    return acc;
  };

  // com_jacobian: FK + CoM + CoM Jacobian in one call.
  auto com_jacobian = [&] {
    escape(q.data());
    pin::jacobianCenterOfMass(F, fd, q, false);
    return fd.com[0][0] + fd.Jcom(0, 6);
  };

  // overloading_from_q on the model rooted at the right foot: FK for the hand
  // joint's pose, the tool's weight at its CoM as fext of that joint (local
  // frame, about its origin), static torques without and with it, difference.
  // Either literal RNEA(q, 0, 0[, fext]) or Pinocchio's v = a = 0 versions of
  // it (computeGeneralizedGravity, computeStaticTorque), same values.
  const double tool_mass = 3.4;
  const Vector3d tool_com(0.02, 0.0, -0.05);  // hand frame
  const Vector3d grip = R.frames[rm.frames.at("hand_right")].placement.translation();
  const VectorXd zero = VectorXd::Zero(R.nv);
  std::vector<pin::Force> fext(R.njoints, pin::Force::Zero());
  VectorXd without(R.nv), delta(R.nv);
  auto overloading = [&](bool rnea) {
    escape(rq.data());
    pin::forwardKinematics(R, rd, rq);
    const pin::SE3& o = rd.oMi[rm.hand_joint];  // hand frame = this joint's rotation, origin at grip
    const Vector3d p = o.act(grip) + o.rotation() * tool_com;  // tool CoM, world
    const Vector3d f = tool_mass * g;
    fext[rm.hand_joint] = pin::Force(o.rotation().transpose() * f,
                                     o.rotation().transpose() * (p - o.translation()).cross(f));
    without = rnea ? pin::rnea(R, rd, rq, zero, zero) : pin::computeGeneralizedGravity(R, rd, rq);
    delta = rnea ? pin::rnea(R, rd, rq, zero, zero, fext) : pin::computeStaticTorque(R, rd, rq, fext);
    delta -= without;
    escape(delta.data());
    return delta[6];
  };

  // Correctness, once: ergo order, base (force; moment about the base origin) in world axes.
  bool ok = true;
  for (bool variant : {false, true}) {
    bundle(variant);
    std::vector<double> t(F.nv);
    for (int r = 0; r < 3; ++r) t[r] = (base_rot * tau.head<3>())[r], t[3 + r] = (base_rot * tau.segment<3>(3))[r];
    for (size_t i = 0; i < fm.idx_v.size(); ++i) t[6 + i] = tau[fm.idx_v[i]];
    ok &= check(preset, variant ? "bundle_rnea_gravity tau" : "bundle tau", t,
                read_expect(dir + "/" + preset + ".expect", "tau")) < 1e-9;
    overloading(variant);
    std::vector<double> d;
    for (int i : rm.idx_v) d.push_back(delta[i]);
    ok &= check(preset, variant ? "overloading_from_q_rnea" : "overloading_from_q", d,
                read_expect(dir + "/" + preset + ".expect", "overloading")) < 1e-9;
  }

  std::printf("%s bundle %.1f\n", preset, median_ns([&] { return bundle(false); }));
  std::printf("%s bundle_rnea_gravity %.1f\n", preset, median_ns([&] { return bundle(true); }));
  std::printf("%s fk_all_jacobians %.1f\n", preset, median_ns(fk_all_jacobians));
  std::printf("%s com_jacobian %.1f\n", preset, median_ns(com_jacobian));
  std::printf("%s overloading_from_q %.1f\n", preset, median_ns([&] { return overloading(false); }));
  std::printf("%s overloading_from_q_rnea %.1f\n", preset, median_ns([&] { return overloading(true); }));
  std::fflush(stdout);
  return ok;
}

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "build";
  std::fprintf(stderr, "pinocchio %s, eigen %d.%d.%d\n", PINOCCHIO_VERSION, EIGEN_WORLD_VERSION,
               EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  bool ok = run(dir, "sagittal");
  ok &= run(dir, "whole_body");
  if (!ok) std::fprintf(stderr, "CHECK FAILED\n");
  return ok ? 0 : 1;
}
