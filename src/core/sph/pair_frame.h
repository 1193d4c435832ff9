/* The fluid's pairs in cell order, in chunks of consecutive slots, so that the SPH sums'
   pair loops read their neighbours from contiguous memory and vectorise without gathers
   (indexed loads cost this machine's cores as much as the pair arithmetic itself).

   Built from the host's half neighbour list at each re-neighbouring: the atoms of the list
   get slots, cell by cell (cells of about one particle spacing on a grid anchored at the
   origin, taken in columns of 2 x 2 cells across y and z that run along x, so that four
   consecutive slots are a square of neighbours and the order does not depend on when the
   frame was built); every pair of the list is kept exactly once, by the one of its two
   atoms with the lower slot when both are local, by the local one otherwise (the pair set
   is the host's: its exclusions stand); each owner's partners, in slot order, are cut into
   chunks of `width` consecutive slots (aligned to multiples of width) with a bit mask of
   the partners among them. A pair
   loop reads the owner's record once and each chunk's `width` records as vectors, computes
   both atoms' terms with the masked lanes at exactly zero, and adds the partners' terms to
   per-slot sums with vector stores (the slots of one chunk are distinct).

   Between two builds the loops walk a pruned subset (prune()): the chunks with a lane within
   a radius a little beyond the kernels' reach at the positions of the prune. The host's list
   reaches its cutoff plus a skin (60% of the bench box's listed pairs lie within the
   support); a chunk whose lanes all lie beyond both atoms' supports adds exact zeros, so
   leaving it out changes no sum, and the model prunes again before any atom could have
   moved into reach (SphModel::keep_pruned). Host-free. */
#ifndef FLUIDS_CORE_SPH_PAIR_FRAME_H
#define FLUIDS_CORE_SPH_PAIR_FRAME_H

#include <cstdint>
#include <utility>
#include <vector>

namespace fluids::sph {

struct PairLists;
struct AtomView;

// chunk_lanes.v[bits][l]: bit l of a chunk's mask, as a double (1 or 0). Four lanes: one
// 256-bit vector of doubles; on this machine's cores (AMD Zen 4) a 512-bit operation costs
// two 256-bit ones, and with the narrower chunks fewer lanes are masked (56% of the lanes
// carry a pair on the benchmark's lattice, 36% with eight).
struct ChunkLanes {
  static constexpr int width = 4;
  double v[1 << width][width];
  constexpr ChunkLanes() : v() {
    for (int b = 0; b < (1 << width); b++)
      for (int l = 0; l < width; l++) v[b][l] = (b >> l) & 1 ? 1.0 : 0.0;
  }
};
inline constexpr ChunkLanes chunk_lanes{};

class PairFrame {
 public:
  static constexpr int width = ChunkLanes::width;  // slots per chunk

  // From the half list (pairs of a mobile atom and a boundary particle are not the list
  // loop's and are left out, as the loops always did); spacing: the cell size (a constant
  // of the run, so that the order is the same whenever the frame is built).
  void build(const AtomView &atoms, const PairLists &pairs, double spacing);
  // The chunks the loops walk: of the built ones, those with a listed lane nearer than
  // radius at the positions x, y, z (slot order, `width` padding slots after the last).
  // After build(), until the first prune: all of them.
  void prune(const double *x, const double *y, const double *z, double radius);

  int slots() const { return static_cast<int>(atom_.size()); }
  int atom(int slot) const { return atom_[slot]; }  // host index of a slot
  // the owners (slots, ascending) and each one's chunks [chunk_begin(k), chunk_begin(k + 1)),
  // of the pruned set
  int owners() const { return static_cast<int>(owner_.size()); }
  int owner(int k) const { return owner_[k]; }
  int chunk_begin(int k) const { return owner_chunks_[k]; }
  int chunk_start(int c) const { return chunk_start_[c]; }
  std::uint8_t chunk_mask(int c) const { return chunk_mask_[c]; }
  // lane l of a chunk with mask bits: 1 for a partner, 0 for a slot to skip. Read from a
  // table rather than shifted out of the mask, which the vectoriser refuses.
  static const double *lanes(std::uint8_t bits) { return chunk_lanes.v[bits]; }
  long long pairs() const { return npairs_; }
  int chunks() const { return static_cast<int>(chunk_start_.size()); }
  int built_chunks() const { return static_cast<int>(built_start_.size()); }

 private:
  std::vector<int> atom_, slot_of_, owner_, owner_chunks_, chunk_start_;
  std::vector<std::uint8_t> chunk_mask_;
  // the chunks as built, which prune() selects from
  std::vector<int> built_owner_, built_owner_chunks_, built_start_;
  std::vector<std::uint8_t> built_mask_;
  std::vector<int> count_, partners_, partner_count_, owners_by_partner_, fill_;
  std::vector<std::pair<long long, int>> keyed_;
  long long npairs_ = 0;
};

}  // namespace fluids::sph

#endif
