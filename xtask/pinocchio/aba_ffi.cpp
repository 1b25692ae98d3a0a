// Pinocchio's ABA on the occupant mechanism for any n, behind a C interface, so that
// `cargo bench -p occupant-tests --bench dynamics` can time it in the same process and
// the same session as the generated kernels (compiled by tests/build.rs only when
// OCCUPANT_PINOCCHIO_PREFIX names a Pinocchio install: `bash xtask/pinocchio/run.sh
// --bench`). Not part of the product.
//
// The mechanism: a free-flyer torso 1, spherical joints down the torso chain to torso
// n, a 3-dof translation (the extensible neck) from torso 1 and a spherical joint to
// the head: nv = 3n + 9, as the model's coordinates. Body data are Chapter-8-like;
// ABA's cost does not depend on their values.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

using namespace pinocchio;

namespace {
struct Anchor {
  Model model;
  Data data;
  explicit Anchor(const Model &m) : model(m), data(m) {}
};

Inertia inertia(double mass, double ixx, double iyy, double izz, Eigen::Vector3d c) {
  return Inertia(mass, c, (Eigen::Matrix3d() << ixx, 0, 0, 0, iyy, 0, 0, 0, izz).finished());
}

Model occupant(int n) {
  Model m;
  SE3 id = SE3::Identity();
  auto parent = m.addJoint(0, JointModelFreeFlyer(), id, "torso1");
  m.appendBodyToJoint(parent, inertia(20.0, 0.5, 0.4, 0.3, Eigen::Vector3d::Zero()), id);
  auto torso1 = parent;
  for (int j = 2; j <= n; j++) {
    SE3 joint(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.05, 0, 0.13));
    auto t = m.addJoint(parent, JointModelSpherical(), joint, "torso" + std::to_string(j));
    m.appendBodyToJoint(t, inertia(15.0, 0.3, 0.3, 0.2, Eigen::Vector3d(0.05, 0, 0.11)), id);
    parent = t;
  }
  SE3 nt(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.05, 0, -0.2));
  auto neck = m.addJoint(torso1, JointModelTranslation(), nt, "neck");
  auto head = m.addJoint(neck, JointModelSpherical(), id, "head");
  m.appendBodyToJoint(head, inertia(4.5, 0.02, 0.025, 0.015, Eigen::Vector3d(0.02, 0, -0.08)), id);
  return m;
}
}  // namespace

extern "C" {
// A new mechanism with n torso elements (free it with occupant_aba_free).
void *occupant_aba_new(int n) { return new Anchor(occupant(n)); }
void occupant_aba_free(void *a) { delete static_cast<Anchor *>(a); }
int occupant_aba_nq(const void *a) { return static_cast<const Anchor *>(a)->model.nq; }
int occupant_aba_nv(const void *a) { return static_cast<const Anchor *>(a)->model.nv; }
// A random configuration (unit quaternions where the joints have them) into q[nq].
void occupant_aba_random_q(const void *a, double *q) {
  const Model &m = static_cast<const Anchor *>(a)->model;
  Eigen::Map<Eigen::VectorXd>(q, m.nq) =
      randomConfiguration(m, -Eigen::VectorXd::Ones(m.nq), Eigen::VectorXd::Ones(m.nq));
}
// ddq[nv] = ABA(q[nq], v[nv], tau[nv]).
void occupant_aba(void *a, const double *q, const double *v, const double *tau, double *ddq) {
  Anchor *s = static_cast<Anchor *>(a);
  const int nq = s->model.nq, nv = s->model.nv;
  aba(s->model, s->data, Eigen::Map<const Eigen::VectorXd>(q, nq),
      Eigen::Map<const Eigen::VectorXd>(v, nv), Eigen::Map<const Eigen::VectorXd>(tau, nv));
  Eigen::Map<Eigen::VectorXd>(ddq, nv) = s->data.ddq;
}
}
