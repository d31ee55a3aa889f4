// Times Pinocchio's C++ algorithms on a URDF, for scripts/bench_dynamics.py.
// Prints one line per algorithm: "<name> <median ns per call>".
// Build (see bench_dynamics.py): g++ -O3 -DNDEBUG against the pin wheel's cmeel.prefix.
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

using namespace pinocchio;

template <typename F>
double median_ns(F&& f, int calls) {
  std::vector<double> samples;
  for (int rep = 0; rep < 31; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) f(i);
    auto t1 = std::chrono::steady_clock::now();
    samples.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  std::sort(samples.begin(), samples.end());
  return samples[samples.size() / 2];
}

int main(int argc, char** argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: %s URDF EE_FRAME [LOCK_FROM]\n", argv[0]); return 2; }
  Model full;
  pinocchio::urdf::buildModel(argv[1], full);
  Model model = full;
  if (argc > 3) {  // lock joints LOCK_FROM.. at zero (the paper's 3-DOF plant)
    int from = std::stoi(argv[3]);
    std::vector<JointIndex> lock;
    for (JointIndex j = from; j < (JointIndex)full.njoints; ++j) lock.push_back(j);
    model = buildReducedModel(full, lock, Eigen::VectorXd::Zero(full.nq));
  }
  Data data(model);
  const int K = 256;
  std::vector<Eigen::VectorXd> q(K), v(K), a(K), tau(K);
  std::srand(42);
  for (int k = 0; k < K; ++k) {
    q[k] = Eigen::VectorXd::Random(model.nq);
    v[k] = Eigen::VectorXd::Random(model.nv);
    a[k] = Eigen::VectorXd::Random(model.nv);
    tau[k] = Eigen::VectorXd::Random(model.nv);
  }
  FrameIndex ee = model.getFrameId(argv[2]);
  Data::Matrix6x J(6, model.nv);
  const int calls = 2000;
  std::printf("rnea %.2f\n", median_ns([&](int i) { rnea(model, data, q[i % K], v[i % K], a[i % K]); }, calls));
  std::printf("crba %.2f\n", median_ns([&](int i) { crba(model, data, q[i % K]); }, calls));
  std::printf("aba %.2f\n", median_ns([&](int i) { aba(model, data, q[i % K], v[i % K], tau[i % K]); }, calls));
  std::printf("forward_dynamics %.2f\n", median_ns([&](int i) {
    crba(model, data, q[i % K]);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    nonLinearEffects(model, data, q[i % K], v[i % K]);
    data.ddq = data.M.llt().solve(tau[i % K] - data.nle);
  }, calls));
  std::printf("gravity %.2f\n", median_ns([&](int i) { computeGeneralizedGravity(model, data, q[i % K]); }, calls));
  std::printf("forward_kinematics %.2f\n", median_ns([&](int i) { framesForwardKinematics(model, data, q[i % K]); }, calls));
  std::printf("jacobian %.2f\n", median_ns([&](int i) { J.setZero(); computeFrameJacobian(model, data, q[i % K], ee, LOCAL_WORLD_ALIGNED, J); }, calls));
  return 0;
}
