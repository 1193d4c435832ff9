/* Forcing sub-models of the LB step, chosen at setup and resolved into the kernels'
   template argument (no per-node branch on the choice):
   - NoForce: no body force (the populations' own momentum only);
   - ConstantForce: a uniform body acceleration a, force density F = rho a
     (CollisionParams::accel);
   - a force density per node: the Shan-Chen interaction of several components, plus rho a
     when a body acceleration is set, which the staged multi-component step
     (shan_chen.h) computes before its collision; LbModel::configure picks it whenever
     there are several components.
   Each applies the force with Guo et al. (2002): the source term of collision.h (guo(),
   trt_pair()) and the half-force shift of the velocity, u = (sum f c + F/2) / rho. */
#ifndef FLUIDS_CORE_LB_FORCING_H
#define FLUIDS_CORE_LB_FORCING_H

namespace fluids::lb {

struct NoForce {
  static constexpr bool kActive = false;
  static constexpr const char *name = "none";
};
struct ConstantForce {
  static constexpr bool kActive = true;
  static constexpr const char *name = "constant";
};
}  // namespace fluids::lb

#endif
