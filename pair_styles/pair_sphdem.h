/* pair_style sphdem: fluid-fluid SPH of the SPH-DEM method (Robinson, Ramaioli &
   Luding 2014): continuity equation and momentum equation with variable-h (Omega)
   terms, laminar (Morris 1997), stress (Monaghan & Gingold 1983) or artificial (Monaghan 1992) viscosity, and the pressure
   gradient in the symmetric sum form or the corrected difference form (full kernels; see
   core/sph/pressure_gradient.h). The per-atom state is held by fix sphdem/fluid; the
   kernel, viscosity and pressure forms are chosen by keyword and resolved once, in
   init_style(), into one templated loop. */
#ifdef PAIR_CLASS

PairStyle(sphdem,PairSphdem)

#else

#ifndef LMP_PAIR_SPHDEM_H
#define LMP_PAIR_SPHDEM_H

#include <vector>

#include "pair.h"
#include "core/sph/cell_list.h"
#include "core/sph/pressure_gradient.h"

namespace LAMMPS_NS {

class FixSphdemFluid;

class PairSphdem : public Pair {
 public:
  PairSphdem(class LAMMPS *);
  ~PairSphdem();
  void compute(int, int);
  void settings(int, char **);
  void coeff(int, char **);
  void init_style();
  double init_one(int, int);

  enum class Viscosity { Laminar, Stress, Artificial };
  enum class PressureForm { Sum, Difference };

  // Fluid-boundary pairs, in our own list (half-list semantics: the first atom is local,
  // the second is updated too when local). Boundary particles never move, so LIGGGHTS's
  // lists need not hold them at all (`neigh_modify include` a group without them): a cell
  // of 34,000 wall particles then costs LIGGGHTS nothing at each re-neighbouring, and this
  // list is found from the mobile fluid alone. Current for this step's neighbour lists
  // (fix sphdem/couple reads it before the pair compute, to know the wetted walls).
  struct WallPair {
    int i, j;
  };
  const std::vector<WallPair> &wall_pairs();

 private:
  using LoopFn = void (PairSphdem::*)();
  template <class Kernel> void density_rate_loop();
  template <class Kernel, Viscosity V, PressureForm P> void force_loop();
  template <class Kernel> LoopFn select_force_loop() const;
  void allocate();
  void check_membership();
  void build_wall_pairs();
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  void check_hybrid_coeffs();

  LoopFn density_rate_ = nullptr, forces_ = nullptr;

  int kernel_ = 0;             // 0 Wendland C2, 1 cubic spline
  Viscosity viscosity_ = Viscosity::Laminar;
  double alpha_ = 0.0;         // artificial viscosity coefficient
  PressureForm pressure_ = PressureForm::Sum;
  FixSphdemFluid *fluid_ = nullptr;
  double *omega_sum_ = nullptr;  // sum_b m_b dW_ab/dh_a, per local atom
  double *fill_sum_ = nullptr;   // sum_{b != a} (m_b/rho_b) W_ab(h_a) / (1 - self term): how full a's kernel is
  // The difference form's per-local-atom state (pressure difference only): the atom's share
  // of that form, the moment matrix and the uncorrected gradient sum_b V_b (P_b - P_a) grad W
  struct DifferenceSums {
    double share = 0.0;
    fluids::sph::Moment moment;
    double grad[3] = {0.0, 0.0, 0.0};
  };
  std::vector<DifferenceSums> diff_;
  // Per-atom values the pair loops read, packed per atom (local + ghost) so that one
  // neighbour costs one or two cache lines instead of one line per LIGGGHTS array.
  struct Packed {
    double x, y, z, h, vx, vy, vz, m, hinv, pterm, rho, cs, p;
    bool wall;  // a boundary particle: its pairs come from wall_pairs_
  };
  // The separation a - b and whether it lies within the larger of the two supports
  // (s2: the support squared in units of h^2); both loops start each pair with it.
  static bool in_support(const Packed &a, const Packed &b, double s2, double &dx, double &dy, double &dz,
                         double &rsq) {
    dx = a.x - b.x;
    dy = a.y - b.y;
    dz = a.z - b.z;
    rsq = dx * dx + dy * dy + dz * dz;
    const double hm = a.h > b.h ? a.h : b.h;
    return rsq < s2 * hm * hm;
  }
  Packed *packed_ = nullptr;
  int npacked_ = 0;
  void pack_atoms(bool state);
  int nmax_ = 0;
  bool membership_checked_ = false;
  bigint membership_natoms_ = -1;  // atom->natoms at the last check

  std::vector<WallPair> wall_pairs_;
  std::vector<int> walls_, ghost_mobile_;
  std::vector<const double *> walls_x_, ghost_mobile_x_;
  fluids::sph::CellList wall_cells_, ghost_mobile_cells_;
  bigint wall_pairs_built_ = -1;  // neighbor->lastcall at the last build
  int wall_pairs_nall_ = -1;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::PairSphdem::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, "Pair sphdem").fail(fmt, a...);
}

#endif
#endif
