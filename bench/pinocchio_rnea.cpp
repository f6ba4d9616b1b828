// Times Pinocchio's C++ pinocchio::rnea on the IRB120 model and the 1000 states of
// crates/burnish/benches/dynamics.rs (same xorshift stream), for bench/dynamics_peer.py.
//
// Usage: pinocchio_rnea MODEL_FILE [ROUNDS]
// MODEL_FILE (written by bench/dynamics_peer.py from tools/refgen/dynamics_pinocchio.py's builder):
//   line 1: gx gy gz
//   then 6 lines, one per joint, base to flange:
//     R00 R01 R02 R10 R11 R12 R20 R21 R22 px py pz   placement on the parent joint (RZ joint after it)
//     mass cx cy cz Ixx Ixy Ixz Iyy Iyz Izz          body in the joint frame (tensor about the COM)
//     lower upper                                    joint range [rad]
// Prints the checksum (sum of all torques over the 1000 states) and the median ns per call.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <vector>

#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

namespace {

constexpr int kStates = 1000;

// xorshift64 (13, 7, 17), the stream of the Rust bench.
struct Stream {
  std::uint64_t s;
  double uniform() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s >> 11) / static_cast<double>(std::uint64_t(1) << 53);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL_FILE [ROUNDS]\n", argv[0]);
    return 2;
  }
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 300;
  std::ifstream in(argv[1]);
  double g[3];
  in >> g[0] >> g[1] >> g[2];
  pinocchio::Model model;
  model.gravity.linear() << g[0], g[1], g[2];
  std::vector<double> lower(6), upper(6);
  pinocchio::JointIndex parent = 0;
  for (int i = 0; i < 6; ++i) {
    Eigen::Matrix3d r;
    Eigen::Vector3d p, c;
    for (int k = 0; k < 9; ++k) in >> r(k / 3, k % 3);
    in >> p[0] >> p[1] >> p[2];
    double m, ixx, ixy, ixz, iyy, iyz, izz;
    in >> m >> c[0] >> c[1] >> c[2] >> ixx >> ixy >> ixz >> iyy >> iyz >> izz;
    in >> lower[i] >> upper[i];
    if (!in) {
      std::fprintf(stderr, "malformed model file at joint %d\n", i + 1);
      return 2;
    }
    Eigen::Matrix3d inertia;
    inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    parent = model.addJoint(parent, pinocchio::JointModelRZ(), pinocchio::SE3(r, p),
                            "joint" + std::to_string(i + 1));
    model.appendBodyToJoint(parent, pinocchio::Inertia(m, c, inertia), pinocchio::SE3::Identity());
  }
  pinocchio::Data data(model);

  Stream s{0x9E3779B97F4A7C15ull};
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int k = 0; k < kStates; ++k) {
    Eigen::VectorXd q(6), v(6), a(6);
    for (int i = 0; i < 6; ++i) q[i] = lower[i] + (upper[i] - lower[i]) * s.uniform();
    for (int i = 0; i < 6; ++i) v[i] = -2.0 + 4.0 * s.uniform();
    for (int i = 0; i < 6; ++i) a[i] = -5.0 + 10.0 * s.uniform();
    qs.push_back(q);
    vs.push_back(v);
    as.push_back(a);
  }

  double checksum = 0.0;
  for (int k = 0; k < kStates; ++k) checksum += pinocchio::rnea(model, data, qs[k], vs[k], as[k]).sum();
  std::printf("checksum %.12e\n", checksum);

  std::vector<double> per_call;
  double sink = 0.0;
  for (int r = 0; r < rounds + 20; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kStates; ++k) sink += pinocchio::rnea(model, data, qs[k], vs[k], as[k])[0];
    const auto t1 = std::chrono::steady_clock::now();
    if (r >= 20) {  // the first rounds warm the caches and the branch predictors
      per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kStates);
    }
  }
  std::sort(per_call.begin(), per_call.end());
  std::printf("median_ns_per_call %.2f\n", per_call[per_call.size() / 2]);
  std::printf("min_ns_per_call %.2f\n", per_call.front());

  // The Jacobian peer of crates/burnish/benches/kinematics.rs: computeJointJacobians (all joint
  // Jacobians in the world frame, one forward pass) on the same 1000 configurations.
  std::vector<double> jac_per_call;
  for (int r = 0; r < rounds + 20; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kStates; ++k) sink += pinocchio::computeJointJacobians(model, data, qs[k])(0, 5);
    const auto t1 = std::chrono::steady_clock::now();
    if (r >= 20) {
      jac_per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kStates);
    }
  }
  std::sort(jac_per_call.begin(), jac_per_call.end());
  std::printf("jacobian_median_ns_per_call %.2f\n", jac_per_call[jac_per_call.size() / 2]);
  if (sink == 42.0) std::printf("\n");  // keeps the timed calls observable
  return 0;
}
