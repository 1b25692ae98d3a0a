// Pinocchio ABA on the occupant mechanism (n = 3): free-flyer torso 1, spherical joints
// to torso 2 and 3, a 3-dof translation (the extensible neck) and a spherical joint to
// the head. nv = 18. Timing only; not part of the product (`xtask/pinocchio/run.sh`).
// Body data are Chapter-8-like; ABA's cost does not depend on their values.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <chrono>
#include <cstdio>
#include <vector>
#include <algorithm>
using namespace pinocchio;
int main() {
  Model m;
  auto inert = [](double mass, double ixx, double iyy, double izz, Eigen::Vector3d c) {
    return Inertia(mass, c, (Eigen::Matrix3d() << ixx,0,0, 0,iyy,0, 0,0,izz).finished());
  };
  SE3 id = SE3::Identity();
  auto t1 = m.addJoint(0, JointModelFreeFlyer(), id, "torso1");
  m.appendBodyToJoint(t1, inert(20.0, 0.5, 0.4, 0.3, Eigen::Vector3d::Zero()), id);
  SE3 j1(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.05, 0, 0.15));
  auto t2 = m.addJoint(t1, JointModelSpherical(), j1, "torso2");
  m.appendBodyToJoint(t2, inert(15.0, 0.3, 0.3, 0.2, Eigen::Vector3d(0.05, 0, 0.12)), id);
  SE3 j2(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.05, 0, 0.12));
  auto t3 = m.addJoint(t2, JointModelSpherical(), j2, "torso3");
  m.appendBodyToJoint(t3, inert(18.0, 0.3, 0.2, 0.3, Eigen::Vector3d(0.05, 0, 0.1)), id);
  SE3 nt(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.05, 0, -0.2));
  auto neck = m.addJoint(t1, JointModelTranslation(), nt, "neck");
  auto head = m.addJoint(neck, JointModelSpherical(), id, "head");
  m.appendBodyToJoint(head, inert(4.5, 0.02, 0.025, 0.015, Eigen::Vector3d(0.02, 0, -0.08)), id);
  Data d(m);
  std::printf("nq %d nv %d\n", (int)m.nq, (int)m.nv);
  const int N = 1000;
  std::vector<Eigen::VectorXd> qs, vs, ts;
  for (int i = 0; i < N; i++) {
    qs.push_back(randomConfiguration(m, -Eigen::VectorXd::Ones(m.nq), Eigen::VectorXd::Ones(m.nq)));
    vs.push_back(Eigen::VectorXd::Random(m.nv));
    ts.push_back(Eigen::VectorXd::Random(m.nv));
  }
  double sink = 0;
  for (int rep = 0; rep < 3; rep++) {
    std::vector<double> per;
    for (int k = 0; k < 100; k++) {
      auto a = std::chrono::steady_clock::now();
      for (int i = 0; i < N; i++) { aba(m, d, qs[i], vs[i], ts[i]); sink += d.ddq[0]; }
      auto b = std::chrono::steady_clock::now();
      per.push_back(std::chrono::duration<double, std::nano>(b - a).count() / N);
    }
    std::sort(per.begin(), per.end());
    std::printf("ABA: median %.1f ns, min %.1f ns (batch means over %d inputs)\n", per[per.size()/2], per[0], N);
  }
  std::printf("%g\n", sink);
}
