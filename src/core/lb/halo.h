/* Halo exchange of a lattice block with its neighbours on a Cartesian process grid
   (LIGGGHTS's, passed in by the adapter). Dimensions are exchanged one after the
   other, each including the halo layers already filled, so edge nodes (which D3Q19
   needs) arrive too; only populations that cross the face are sent. A side at a non-periodic box face is not exchanged: its halo
   holds wall nodes. With one rank along a periodic dimension the copy is local. It reads and
   writes the populations through their canonical view (lattice.h), so the same populations
   cross on either arrangement of an in-place array, and into the slots the next step pulls. */
#ifndef FLUIDS_CORE_LB_HALO_H
#define FLUIDS_CORE_LB_HALO_H

#include <mpi.h>

#include <vector>

#include "core/lb/lattice.h"

namespace fluids::lb {

struct ProcessGrid {
  MPI_Comm comm = MPI_COMM_NULL;
  int me = 0;
  int left[3] = {0, 0, 0}, right[3] = {0, 0, 0};   // neighbour ranks
  bool has_left[3] = {true, true, true};           // false at a wall face of the box
  bool has_right[3] = {true, true, true};
};

class HaloExchange {
 public:
  // Exchange the halo of the populations that the next step will pull (f_next before swap),
  // every component's in one message per face.
  // all_populations: send all 19, so that moments of halo nodes are valid too (needed when
  // particles refill uncovered nodes from their neighbours' densities).
  void exchange(Lattice &lat, bool next, const ProcessGrid &grid, bool all_populations = false);
  // Exchange the halo of a scalar field with one value per storage node of lat (edges and
  // corners included, as for the populations); halo nodes at a wall face keep their value.
  // wall_layers: the halo layers at wall faces travel with the planes of the other
  // dimensions, so that a value each rank computes in its wall layer reaches the
  // neighbours' halo corners (the virtual density of walls read by D3Q19's edge links).
  void exchange_field(const Lattice &lat, std::vector<double> &field, const ProcessGrid &grid,
                      bool wall_layers = false);

 private:
  // Only the 5 populations that cross the face towards the receiver are sent (those
  // with c_d = sign): the others are never pulled from the halo.
  // sign = 0: all populations
  void pack(const Lattice &lat, bool next, int d, int layer, int sign, double *buf) const;
  void unpack(Lattice &lat, bool next, int d, int layer, int sign, const double *buf) const;
  void copy_local(Lattice &lat, bool next, int d, int from_layer, int to_layer, int sign) const;
  std::vector<double> send_, recv_;
};

}  // namespace fluids::lb

#endif
